<launch>
  <!-- vergence rig: the camera poses in base_link as MoveIt Calibration writes them (args: x y z qx qy qz qw frame_id child_frame_id) -->
  <!-- xyz="0.90000000000000002 -0.14999999999999999 0" rpy="-1.5707963267948966 0 1.4056476493802699" -->
  <node pkg="tf2_ros" type="static_transform_publisher" name="left_broadcaster"
      args="0.90000000000000002 -0.14999999999999999 0 -0.53953660378730506 -0.45705607224241179 0.45705607224241179 0.53953660378730495 base_link left_optical_frame" />
  <!-- xyz="0.90000000000000002 0.14999999999999999 0" rpy="-1.5707963267948966 0 1.7359450042095235" -->
  <node pkg="tf2_ros" type="static_transform_publisher" name="right_broadcaster"
      args="0.90000000000000002 0.14999999999999999 0 -0.45705607224241179 -0.53953660378730495 0.53953660378730506 0.45705607224241179 base_link right_optical_frame" />
</launch>
