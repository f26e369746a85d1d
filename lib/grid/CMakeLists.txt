# Occupancy and terrain maps from disparity: pure functions and map classes on
# images and poses (no files). Occupancy: grid_geometry (the voxel box), dda (ray
# traversal), sensor_model (log-odds, inverse sensor model), occupancy (the 3D
# map), projection (2D layers, costmap convention). Terrain (LS3-style):
# terrain_layers (the 2D contract), terrain_map (voxel-column tiles),
# terrain_filter, terrain_geometry, terrain_negative, terrain_cell_view, vegetation_pixels /
# _counts / _classifier, terrain_update (one frame's steps), path_query.
file(GLOB NOCTUA_GRID_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(noctua_grid STATIC ${NOCTUA_GRID_SOURCES})
target_link_libraries(noctua_grid PUBLIC noctua_stereo noctua_core TBB::tbb ${NOCTUA_OPENCV_LIBS})
