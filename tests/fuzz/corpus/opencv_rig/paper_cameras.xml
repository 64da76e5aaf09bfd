<?xml version="1.0"?>
<opencv_storage>
<cameras>
  <_>
    <name>left</name>
    <image_width>640</image_width>
    <image_height>480</image_height>
    <camera_matrix type_id="opencv-matrix">
      <rows>3</rows>
      <cols>3</cols>
      <dt>d</dt>
      <data>
        9.6150000000000000e+02 0. 320. 0. 9.6150000000000000e+02 240. 0.
        0. 1.</data></camera_matrix>
    <distortion_coefficients type_id="opencv-matrix">
      <rows>5</rows>
      <cols>1</cols>
      <dt>d</dt>
      <data>
        -5.0000000000000003e-02 0. 0. 0. 0.</data></distortion_coefficients>
    <R type_id="opencv-matrix">
      <rows>3</rows>
      <cols>3</cols>
      <dt>d</dt>
      <data>
        1.6439898730535729e-01 9.8639392383214375e-01 0. 0. 0. -1.
        -9.8639392383214375e-01 1.6439898730535729e-01 0.</data></R>
    <T type_id="opencv-matrix">
      <rows>3</rows>
      <cols>1</cols>
      <dt>d</dt>
      <data>
        0. 0. 9.1241437954473292e-01</data></T></_>
  <_>
    <name>right</name>
    <image_width>640</image_width>
    <image_height>480</image_height>
    <camera_matrix type_id="opencv-matrix">
      <rows>3</rows>
      <cols>3</cols>
      <dt>d</dt>
      <data>
        9.6150000000000000e+02 0. 320. 0. 9.6150000000000000e+02 240. 0.
        0. 1.</data></camera_matrix>
    <distortion_coefficients type_id="opencv-matrix">
      <rows>5</rows>
      <cols>1</cols>
      <dt>d</dt>
      <data>
        -5.0000000000000003e-02 0. 0. 0. 0.</data></distortion_coefficients>
    <R type_id="opencv-matrix">
      <rows>3</rows>
      <cols>3</cols>
      <dt>d</dt>
      <data>
        -1.6439898730535729e-01 9.8639392383214375e-01 0. 0. 0. -1.
        -9.8639392383214375e-01 -1.6439898730535729e-01 0.</data></R>
    <T type_id="opencv-matrix">
      <rows>3</rows>
      <cols>1</cols>
      <dt>d</dt>
      <data>
        0. 0. 9.1241437954473292e-01</data></T></_></cameras>
</opencv_storage>
