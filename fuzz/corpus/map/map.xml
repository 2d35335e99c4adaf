<?xml version="1.0"?>
<opencv_storage>
<dpsym_format>1</dpsym_format>
<dpsym_params>PlaceMap</dpsym_params>
<dpsym_map_format>1</dpsym_map_format>
<localisation>
  <descriptor>axes</descriptor>
  <bands>1</bands>
  <fourier_coefficients>16</fourier_coefficients>
  <candidates>64</candidates></localisation>
<places>
  <count>2</count>
  <width>6</width>
  <labels>
    hall "a&quot;b [x] {y}: #z"</labels>
  <poses type_id="opencv-matrix">
    <rows>2</rows>
    <cols>4</cols>
    <dt>d</dt>
    <data>
      1. 1. 2. 90. 0. 0. 0. 0.</data></poses>
  <descriptors type_id="opencv-matrix">
    <rows>2</rows>
    <cols>6</cols>
    <dt>d</dt>
    <data>
      5.0000000000000000e-01 5.0000000000000000e-01
      5.0000000000000000e-01 5.0000000000000000e-01
      5.0000000000000000e-01 5.0000000000000000e-01
      -2.5000000000000000e-01 -2.5000000000000000e-01
      -2.5000000000000000e-01 -2.5000000000000000e-01
      -2.5000000000000000e-01 -2.5000000000000000e-01</data></descriptors></places>
</opencv_storage>
