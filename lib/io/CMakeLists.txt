add_library(noctua_io STATIC
  atomic_file.cpp
  disparity_codec.cpp
  image_io.cpp
  json_file.cpp
  manifest.cpp
  sidecar.cpp)
target_link_libraries(noctua_io PUBLIC noctua_core ${OpenCV_LIBS} PRIVATE PkgConfig::OIIO opencv_imgcodecs)
