add_library(noctua_io STATIC
  atomic_file.cpp
  disparity_codec.cpp
  exr_check.cpp
  image_io.cpp
  input_file.cpp
  json_file.cpp
  object_reader.cpp
  manifest.cpp
  netpbm.cpp
  point_cloud.cpp
  pose_json.cpp
  tum_poses.cpp
  kit_ins.cpp
  png_check.cpp
  sidecar.cpp)
target_link_libraries(noctua_io PUBLIC noctua_core Eigen3::Eigen ${NOCTUA_OPENCV_LIBS} PRIVATE PkgConfig::OIIO ZLIB::ZLIB)
