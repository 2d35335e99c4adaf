<?xml version="1.0"?>
<opencv_storage>
<dpsym_format>1</dpsym_format>
<dpsym_params>MotionParams</dpsym_params>
<motion>
  <reference_frames>1</reference_frames>
  <update>fixed</update>
  <update_rate>5.0000000000000003e-02</update_rate>
  <smoothing>0</smoothing>
  <roi_width>32</roi_width>
  <error>paper</error>
  <variance_floor>1.</variance_floor>
  <peaks>1</peaks>
  <peak_separation>0</peak_separation>
  <tracker>0</tracker>
  <frame_rate>15.</frame_rate></motion>
</opencv_storage>
