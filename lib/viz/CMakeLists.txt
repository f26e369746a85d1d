add_library(noctua_viz STATIC colorize.cpp svg_plot.cpp)
target_include_directories(noctua_viz PUBLIC ${CMAKE_SOURCE_DIR}/lib)
target_link_libraries(noctua_viz PUBLIC ${NOCTUA_OPENCV_LIBS})
