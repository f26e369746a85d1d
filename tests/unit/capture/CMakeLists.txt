# Device-free capture tests (pairing inputs, frame counters, pools): guarded like every unit test.
file(GLOB NOCTUA_CAPTURE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(FILTER NOCTUA_CAPTURE_TESTS EXCLUDE REGEX "/aravis_[^/]*_test\\.cpp$")
noctua_add_test(capture_test GUARDED SOURCES ${NOCTUA_CAPTURE_TESTS} LIBS noctua_capture)
# Against real Aravis protocol on loopback (fake cameras in a private network
# namespace, tests/support/fake_gv_cameras): its own executable, not GUARDED,
# because tearing down a camera whose process was killed blocks ~5 s inside
# Aravis, past the guard's 5 s per test. Every wait in it is bounded.
file(GLOB NOCTUA_ARAVIS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/aravis_*_test.cpp)
noctua_add_test(capture_aravis_test SOURCES ${NOCTUA_ARAVIS_TESTS} LIBS noctua_capture noctua_fake_gv_cameras)
