<?xml version="1.0"?>
<opencv_storage>
<dpsym_format>1</dpsym_format>
<dpsym_params>PlaceMap</dpsym_params>
<dpsym_map_format>2</dpsym_map_format>
<localisation>
  <descriptor>axes</descriptor>
  <bands>1</bands>
  <fourier_coefficients>16</fourier_coefficients>
  <candidates>64</candidates></localisation>
<settings>
  <front_end>
    <kind>hyperbolic</kind>
    <width>8</width>
    <height>4</height>
    <min_elevation>-40.</min_elevation>
    <max_elevation>20.</max_elevation>
    <inner>2.0000000000000001e-01</inner>
    <annulus>
      <cx>320.</cx>
      <cy>240.</cy>
      <inner_radius>40.</inner_radius>
      <outer_radius>200.</outer_radius></annulus>
    <hyperbolic>
      <a>30.</a>
      <b>40.</b>
      <f>600.</f>
      <u0>320.</u0>
      <v0>240.</v0></hyperbolic>
    <omnidir>
      <camera_matrix type_id="opencv-matrix">
        <rows>3</rows>
        <cols>3</cols>
        <dt>d</dt>
        <data>
          200. 0. 320. 0. 200. 240. 0. 0. 1.</data></camera_matrix>
      <distortion_coefficients type_id="opencv-matrix">
        <rows>1</rows>
        <cols>4</cols>
        <dt>d</dt>
        <data>
          0. 0. 0. 0.</data></distortion_coefficients>
      <xi>1.</xi></omnidir></front_end>
  <pipeline>
    <symmetry>
      <threshold>60.</threshold>
      <w1>1.</w1>
      <w2>1.</w2>
      <w3>1.</w3>
      <mask>band</mask>
      <band>3</band>
      <sector>5.0000000000000000e-01</sector>
      <max_radius>64</max_radius>
      <border>wrap</border>
      <orientation>vertical</orientation>
      <cost>absolute</cost>
      <log_epsilon>4.</log_epsilon>
      <log_scale>32.</log_scale>
      <normalize_sigma>6.</normalize_sigma>
      <census_radius>1</census_radius>
      <end_at_saturation>0</end_at_saturation>
      <saturation_level>255.</saturation_level></symmetry>
    <axes>
      <radius>1</radius>
      <border>follow_symmetry</border></axes>
    <hysteresis>
      <low>8.</low>
      <high>16.</high>
      <border>follow_symmetry</border>
      <binary>0</binary></hysteresis>
    <signature>
      <kind>axes</kind>
      <level>0.</level></signature>
    <noise_threshold>
      <factor>0.</factor>
      <minimum>1.</minimum></noise_threshold></pipeline></settings>
<places>
  <count>1</count>
  <width>4</width>
  <labels>
    only</labels>
  <poses type_id="opencv-matrix">
    <rows>1</rows>
    <cols>4</cols>
    <dt>d</dt>
    <data>
      1. 1. 2. 90.</data></poses>
  <descriptors type_id="opencv-matrix">
    <rows>1</rows>
    <cols>4</cols>
    <dt>d</dt>
    <data>
      1. 3. 2. 5.0000000000000000e-01</data></descriptors></places>
</opencv_storage>
