<?xml version="1.0"?>
<!-- vergence rig: one fixed joint per camera, parent base_link, child the camera's body frame (REP 103); rpy: R = Rz(yaw) Ry(pitch) Rx(roll) -->
<robot name="vergence_rig">
  <link name="base_link"/>
  <link name="left_link"/>
  <joint name="left_link_joint" type="fixed">
    <parent link="base_link"/>
    <child link="left_link"/>
    <origin xyz="0.90000000000000002 -0.14999999999999999 0" rpy="0 0 2.9764439761751662"/>
  </joint>
  <link name="right_link"/>
  <joint name="right_link_joint" type="fixed">
    <parent link="base_link"/>
    <child link="right_link"/>
    <origin xyz="0.90000000000000002 0.14999999999999999 0" rpy="0 0 -2.9764439761751662"/>
  </joint>
</robot>
