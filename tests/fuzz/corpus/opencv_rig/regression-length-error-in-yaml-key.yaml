%YAML:1.0
---
left:
   cameraMatrix: !!opcamera_encv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 500., 0., 320., 0., 500., 240.,<rows>ÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿùÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿ., 0., 1. ]
   distCoevvvvvvvvvvvvvvvvvvvvvvvvvvvvvvffs: [ 0.1, -0.01, 0., 0. ]
   imag)e_size: [ 640, 480 ]
   rvec: !!opencv-matrix
      rows: 3
      cols: 1
      dt: d
      data: [ 0., 0., 1.5707963267948966 ]
   tvec: !!opencv-matrix
      rows: 3
      cols: 1
      dt: d
   :da t a  [ 1., 2., 3. ]
