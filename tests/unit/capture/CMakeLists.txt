# Capture backends, pairing and the sequence writer. Device tests skip (and say
# so) where no camera exists; everything else runs without hardware.
file(GLOB NOCTUA_CAPTURE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(FILTER NOCTUA_CAPTURE_TESTS EXCLUDE REGEX "/aravis_camera_test\\.cpp$")
noctua_add_test(capture_test GUARDED SOURCES ${NOCTUA_CAPTURE_TESTS} LIBS noctua_capture noctua_io)
# V4l2Camera against a scripted device: the executable defines libv4l2's entry
# points itself, so it must not share a binary with tests of real devices.
noctua_add_test(capture_v4l2_fake_test GUARDED SOURCES v4l2_camera_fake.cpp LIBS noctua_capture)
# The Aravis backend against real GigE Vision protocol on loopback (fake cameras in
# a private network namespace, tests/support/fake_gv_cameras): its own executable,
# not GUARDED: its tests stream for seconds (the packet-loss one ~4 s), too close
# to the guard's 5 s per test on a loaded machine. Every wait in it is bounded.
noctua_add_test(capture_aravis_test SOURCES aravis_camera_test.cpp LIBS noctua_capture noctua_fake_gv_cameras)
