# Fake GigE Vision cameras on loopback (arv-fake-gv-camera-0.8 in a private network
# namespace) for the capture unit tests and the noctua-capture CLI tests.
add_library(noctua_fake_gv_cameras STATIC fake_gv_cameras.cpp)
target_include_directories(noctua_fake_gv_cameras PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(noctua_fake_gv_cameras PUBLIC PkgConfig::ARAVIS)
