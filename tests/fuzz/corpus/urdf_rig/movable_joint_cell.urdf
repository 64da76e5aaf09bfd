<?xml version="1.0"?>
<robot name="cell">
  <link name="world"/><link name="base_link"/><link name="arm"/><link name="wrist_cam_optical_frame"/>
  <link name="left_optical_frame"/>
  <joint name="w" type="fixed"><parent link="world"/><child link="base_link"/>
    <origin xyz="0 0 1" rpy="0 0 0"/></joint>
  <joint name="j1" type="revolute"><parent link="base_link"/><child link="arm"/>
    <origin xyz="0 0 0.3"/></joint>
  <joint name="c" type="fixed"><parent link="arm"/><child link="wrist_cam_optical_frame"/></joint>
  <joint name="l" type="fixed"><parent link="base_link"/><child link="left_optical_frame"/>
    <origin xyz="0.5 0 0.2" rpy="0 1.5707963267948966 0"/></joint>
</robot>
