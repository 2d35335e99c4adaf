<?xml version="1.0"?>
<opencv_storage>
<dpsym_format>1</dpsym_format>
<dpsym_params>TrackerParams</dpsym_params>
<tracker>
  <process_noise>60.</process_noise>
  <measurement_noise>5.</measurement_noise>
  <gate>3.</gate>
  <birth_hits>3</birth_hits>
  <birth_window>5</birth_window>
  <max_misses>10</max_misses>
  <initial_velocity_std>45.</initial_velocity_std>
  <max_tracks>16</max_tracks></tracker>
</opencv_storage>
