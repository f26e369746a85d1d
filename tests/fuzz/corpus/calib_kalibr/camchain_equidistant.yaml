cam0:
  camera_model: pinhole
  intrinsics: [520.0, 521.0, 322.0, 238.0]
  distortion_model: equidistant
  distortion_coeffs: [-0.01, 0.002, 0.00029999999999999997, -0.0001]
  resolution: [640, 480]
  rostopic: /cam0/image_raw
cam1:
  T_cn_cnm1:
  - [0.99996142308341818, -0.0010087130615720678, -0.0087255282329887652, -0.12]
  - [0.00099125988708605043, 0.99999750001690713, -0.0020043362422796224, 0.001]
  - [0.0087275282194630727, 0.0019956096550366141, 0.99995992309356241, 0.002]
  - [0.0, 0.0, 0.0, 1.0]
  camera_model: pinhole
  intrinsics: [518.0, 519.0, 317.0, 243.0]
  distortion_model: equidistant
  distortion_coeffs: [-0.01, 0.002, 0.00029999999999999997, -0.0001]
  resolution: [640, 480]
  rostopic: /cam1/image_raw
