ros2 run tf2_ros static_transform_publisher \
  --x 1 --y 2 --z 3 --yaw 0.3 --pitch -0.2 \
  --roll 0.1 --frame-id base_link --child-frame-id cam_optical_frame &
