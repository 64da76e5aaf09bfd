eye_on_hand: false
robot_base_frame: base
tracking_base_frame: camera_link
transformation: {x: 1.0, y: -0.5, z: 0.25, qx: 0, qy: 0, qz: 0.7071067811865476, qw: 0.7071067811865476}
