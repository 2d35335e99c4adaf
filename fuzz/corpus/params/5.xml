<?xml version="1.0"?>
<opencv_storage>
<dpsym_format>1</dpsym_format>
<dpsym_params>HyperbolicMirror</dpsym_params>
<model>
  <a>30.</a>
  <b>40.</b>
  <f>600.</f>
  <u0>320.</u0>
  <v0>240.</v0></model>
</opencv_storage>
