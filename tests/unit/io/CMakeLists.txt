noctua_add_test(io_test
  GUARDED SOURCES image_io_test.cpp disparity_codec_test.cpp sidecar_test.cpp manifest_test.cpp
          atomic_file_test.cpp point_cloud_test.cpp pose_text_test.cpp hostile_input_test.cpp
          exr_check_test.cpp
  LIBS noctua_io)
