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
  <count>1</count>
  <width>3</width>
  <labels>
    only</labels>
  <poses type_id="opencv-matrix">
    <rows>1</rows>
    <cols>4</cols>
    <dt>d</dt>
    <data>
      0. 0. 0. 0.</data></poses>
  <descriptors type_id="opencv-matrix">
    <rows>1</rows>
    <cols>3</cols>
    <dt>d</dt>
    <data>
      1. 1. 1.</data></descriptors></places>
</opencv_storage>
