ros2 run tf2_ros static_transform_publisher --x 1 --y 0 --z 0.5 --yaw 3.141592653589793 --frame-id base_link --child-frame-id camera_link
ros2 run tf2_ros static_transform_publisher --roll -1.5707963267948966 --yaw -1.5707963267948966 --frame-id camera_link --child-frame-id camera_color_optical_frame
