# Obstacle detection from a rectified image and its disparity: pure functions on
# images (no files). VISTA-style chain: foveation (log-polar nodes), affinity
# graph, recursive min s-t cut segmentation (libmaxflow), region boundary
# statistics and edge-consistency check, 3D ellipsoids (obstacle_observation
# is the contract), Kalman tracking with a collision corridor. Ground-robot
# avoidance: window decisions on disparity, ROI depth of detector boxes.
file(GLOB NOCTUA_DETECT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(noctua_detect STATIC ${NOCTUA_DETECT_SOURCES})
target_link_libraries(noctua_detect PUBLIC noctua_stereo noctua_core TBB::tbb PkgConfig::MAXFLOW ${NOCTUA_OPENCV_LIBS})
