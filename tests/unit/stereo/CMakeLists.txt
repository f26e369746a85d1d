noctua_add_test(stereo_test
  SOURCES test_guard.cpp opencv_matchers_test.cpp input_conversion_test.cpp matcher_registry_test.cpp
  LIBS noctua_stereo noctua_io)
