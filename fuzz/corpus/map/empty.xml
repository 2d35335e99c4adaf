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
  <count>0</count>
  <width>0</width>
  <labels>
    </labels></places>
</opencv_storage>
