cam0:
  camera_model: omni
