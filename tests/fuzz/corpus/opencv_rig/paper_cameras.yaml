%YAML:1.0
---
cameras:
   -
      name: left
      image_width: 640
      image_height: 480
      camera_matrix: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 9.6150000000000000e+02, 0., 320., 0.,
             9.6150000000000000e+02, 240., 0., 0., 1. ]
      distortion_coefficients: !!opencv-matrix
         rows: 5
         cols: 1
         dt: d
         data: [ -5.0000000000000003e-02, 0., 0., 0., 0. ]
      R: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 1.6439898730535729e-01, 9.8639392383214375e-01, 0., 0.,
             0., -1., -9.8639392383214375e-01, 1.6439898730535729e-01,
             0. ]
      T: !!opencv-matrix
         rows: 3
         cols: 1
         dt: d
         data: [ 0., 0., 9.1241437954473292e-01 ]
   -
      name: right
      image_width: 640
      image_height: 480
      camera_matrix: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 9.6150000000000000e+02, 0., 320., 0.,
             9.6150000000000000e+02, 240., 0., 0., 1. ]
      distortion_coefficients: !!opencv-matrix
         rows: 5
         cols: 1
         dt: d
         data: [ -5.0000000000000003e-02, 0., 0., 0., 0. ]
      R: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ -1.6439898730535729e-01, 9.8639392383214375e-01, 0., 0.,
             0., -1., -9.8639392383214375e-01, -1.6439898730535729e-01,
             0. ]
      T: !!opencv-matrix
         rows: 3
         cols: 1
         dt: d
         data: [ 0., 0., 9.1241437954473292e-01 ]
