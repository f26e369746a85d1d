# Capture backends, pairing and the sequence writer. Device tests skip (and say
# so) where no camera exists; everything else runs without hardware.
file(GLOB NOCTUA_CAPTURE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
noctua_add_test(capture_test GUARDED SOURCES ${NOCTUA_CAPTURE_TESTS} LIBS noctua_capture noctua_io)
# V4l2Camera against a scripted device: the executable defines libv4l2's entry
# points itself, so it must not share a binary with tests of real devices.
noctua_add_test(capture_v4l2_fake_test GUARDED SOURCES v4l2_camera_fake.cpp LIBS noctua_capture)
