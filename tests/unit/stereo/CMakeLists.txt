noctua_add_test(stereo_test
  GUARDED SOURCES opencv_matchers_test.cpp input_conversion_test.cpp matcher_registry_test.cpp
  LIBS noctua_stereo noctua_io)
