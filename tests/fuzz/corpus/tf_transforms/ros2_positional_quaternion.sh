ros2 run tf2_ros static_transform_publisher 1 2 3 0.047 -0.104 0.144 0.983 base_link cam_optical_frame
