# Synthetic scenes with exact ground truth: scene schema, ray casting, sensor
# models, ground truth. One algorithm per .hpp/.cpp pair, pure functions only
# (files are read and written by tools/noctua-synth). It uses calib (a lower area)
# for the calibration-target descriptions, ChArUco board images and the exact
# calibration of raw rigs.
file(GLOB NOCTUA_SYNTH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(noctua_synth STATIC ${NOCTUA_SYNTH_SOURCES})
target_link_libraries(noctua_synth PUBLIC noctua_core noctua_io noctua_calib opencv_core opencv_imgproc Eigen3::Eigen TBB::tbb)
