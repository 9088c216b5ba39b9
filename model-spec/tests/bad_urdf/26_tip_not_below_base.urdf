<?xml version="1.0"?>
<!-- expect-field: urdf.tip_link -->
<!-- expect-message: does not hang from -->
<!-- expect-in: spec -->
<!-- spec-base: l1 -->
<!-- spec-tip: base -->
<robot name="bad">
  <link name="base"><inertial><mass value="2.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.018"/></inertial></link>
  <link name="l1"><inertial><origin xyz="0 0 -0.1"/><mass value="0.2"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-5"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 -0.05"/><axis xyz="0 1 0"/><limit lower="-1" upper="1"/></joint>
  <link name="tip"/>
  <joint name="tip_frame" type="fixed"><parent link="l1"/><child link="tip"/><origin xyz="0 0 -0.2"/></joint>
</robot>
