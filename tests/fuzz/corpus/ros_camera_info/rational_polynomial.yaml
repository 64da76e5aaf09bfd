image_width: 1280
image_height: 720
camera_name: narrow_stereo/left
camera_matrix:
  rows: 3
  cols: 3
  data: [900.5, 0, 640.25, 0, 901.25, 360.5, 0, 0, 1]
distortion_model: rational_polynomial
distortion_coefficients:
  rows: 1
  cols: 8
  data: [-0.1, 0.01, 0.001, -0.002, 0.0001, 0.02, -0.003, 0.0004]
rectification_matrix:
  rows: 3
  cols: 3
  data: [0.9999, -0.0141, 0, 0.0141, 0.9999, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [900.5, 0, 640.25, -54.03, 0, 901.25, 360.5, 0, 0, 0, 1, 0]
