Node(
  package='tf2_ros',
  executable='static_transform_publisher',
  arguments=[
    '--frame-id', 'base_link', '--child-frame-id', 'cam_optical_frame',
    '--x', '1', '--y', '2', '--z', '3',  # metres
    '--roll', '0.1', '--pitch', '-0.2', '--yaw', '0.3',
  ],
)
