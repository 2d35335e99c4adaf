<?xml version="1.0"?>
<opencv_storage>
<dpsym_format>1</dpsym_format>
<dpsym_params>PlaceMap</dpsym_params>
<dpsym_map_format>1</dpsym_map_format>
<localisation>
  <descriptor>fourier</descriptor>
  <bands>2</bands>
  <fourier_coefficients>3</fourier_coefficients>
  <candidates>64</candidates></localisation>
<places>
  <count>1</count>
  <width>8</width>
  <labels>
    "été"</labels>
  <poses type_id="opencv-matrix">
    <rows>1</rows>
    <cols>4</cols>
    <dt>d</dt>
    <data>
      1. -1. 0. 0.</data></poses>
  <descriptors type_id="opencv-matrix">
    <rows>2</rows>
    <cols>8</cols>
    <dt>d</dt>
    <data>
      9.0533278917308968e-01 3.5026259601067677e-01
      6.2043272106434588e-01 -6.3207958857490576e-01
      -8.1108759405871478e-01 6.3180658806881607e-01
      4.9035322529420659e-02 -2.3832230035971141e-01
      -1.7601048021849031e-01 -4.8892932483722595e-01
      8.8979180470698305e-01 8.0024695742475949e-01
      -8.4216870652508630e-02 6.8261393854808250e-01
      -4.3939974329854770e-01 -2.2912860300546956e-01</data></descriptors></places>
</opencv_storage>
