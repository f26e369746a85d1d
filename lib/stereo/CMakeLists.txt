add_library(noctua_stereo STATIC
  input_conversion.cpp
  matcher_registry.cpp
  opencv_matchers.cpp)
target_link_libraries(noctua_stereo PUBLIC noctua_core ${NOCTUA_OPENCV_LIBS})
