cam0:
  camera_model: pinhole
  distortion_coeffs: [-0.050000000000000003, 0, 0, 0]
  distortion_model: radtan
  intrinsics: [961.5, 961.5, 320, 240]
  resolution: [640, 480]
  rostopic: /left/image_raw
cam1:
  T_cn_cnm1:
    - [0.95806738037772377, -0.015254530573092159, 0.28613667006023558, -0.3427395328947786]
    - [0.016602719643832621, 0.99985952593449139, -0.0022860964076751845, 0.027283988295088817]
    - [-0.28606160937216618, 0.006940881309422253, 0.95818608829916463, 0.02437996845349899]
    - [0, 0, 0, 1]
  cam_overlaps: [0]
  camera_model: pinhole
  distortion_coeffs: [-0.050000000000000003, 0, 0, 0]
  distortion_model: radtan
  intrinsics: [961.5, 961.5, 320, 240]
  resolution: [640, 480]
  rostopic: /right/image_raw
