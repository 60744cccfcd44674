<?xml version="1.0"?>
<package format="2">
  <name>drake_kitting</name>
  <version>0.1.0</version>
  <description>Models of the drake_kitting station: UR5e-class arm, three-finger suction hand, scene, parts.</description>
  <maintainer email="dev@example.invalid">drake_kitting developers</maintainer>
  <license>BSD-3-Clause</license>
</package>
