# a comment: static_transform_publisher 9 9 9 0 0 0 a b
rosrun tf static_transform_publisher 1 2 3 0.3 -0.2 0.1 /base_link /cam_optical_frame 100
