# Stereo capture: camera backends (Aravis for GigE Vision / USB3 Vision, V4L2
# through libv4l2, replay of a recorded sequence), timestamp pairing, a bounded
# queue between acquisition and disk, and the sequence writer (PNG + sidecars +
# an incrementally updated manifest).
file(GLOB NOCTUA_CAPTURE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(noctua_capture STATIC ${NOCTUA_CAPTURE_SOURCES})
target_link_libraries(noctua_capture PUBLIC noctua_io noctua_core PkgConfig::ARAVIS PkgConfig::LIBV4L2 JPEG::JPEG
                      Threads::Threads ${NOCTUA_OPENCV_LIBS})
