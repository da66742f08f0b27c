<?xml version="1.0"?>
<notrobot name="x">
  <link name="a"/>
</notrobot>
