cam0:
  camera_model∆ﬂomni
