# Occupancy (and, later, terrain) maps from disparity: pure functions and map
# classes on images and poses (no files). Layout: grid_geometry (the voxel box),
# dda (ray traversal), sensor_model (log-odds and the inverse sensor model),
# occupancy (the 3D map), projection (2D layers and the costmap convention). The
# LS3-style terrain map will add terrain_*.{hpp,cpp} beside these, sharing
# grid_geometry and projection.
file(GLOB NOCTUA_GRID_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(noctua_grid STATIC ${NOCTUA_GRID_SOURCES})
target_link_libraries(noctua_grid PUBLIC noctua_stereo noctua_core TBB::tbb ${NOCTUA_OPENCV_LIBS})
