# Capture backends, pairing and the sequence writer. Device tests skip (and say
# so) where no camera exists; everything else runs without hardware.
file(GLOB NOCTUA_CAPTURE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
noctua_add_test(capture_test GUARDED SOURCES ${NOCTUA_CAPTURE_TESTS} LIBS noctua_capture)
