<?xml version="1.0"?>
<!-- vergence rig: one fixed joint per camera, parent base_link, child the camera's optical frame; rpy: R = Rz(yaw) Ry(pitch) Rx(roll) -->
<robot name="vergence_rig">
  <link name="base_link"/>
  <link name="left_optical_frame"/>
  <joint name="left_optical_frame_joint" type="fixed">
    <parent link="base_link"/>
    <child link="left_optical_frame"/>
    <origin xyz="0.90000000000000002 -0.14999999999999999 0" rpy="-1.5707963267948966 0 1.4056476493802699"/>
  </joint>
  <link name="right_optical_frame"/>
  <joint name="right_optical_frame_joint" type="fixed">
    <parent link="base_link"/>
    <child link="right_optical_frame"/>
    <origin xyz="0.90000000000000002 0.14999999999999999 0" rpy="-1.5707963267948966 0 1.7359450042095235"/>
  </joint>
</robot>
