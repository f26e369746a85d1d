add_library(noctua_eval STATIC
  disparity_metrics.cpp
  kitti_interpolation.cpp
  error_map.cpp
  regression.cpp
  removal_scores.cpp
  gt_level.cpp
  html_doc.cpp
  range_stats.cpp
  run_report.cpp
  timing_summary.cpp)
target_include_directories(noctua_eval PUBLIC ${CMAKE_SOURCE_DIR}/lib)
target_link_libraries(noctua_eval PUBLIC noctua_core noctua_rig noctua_viz ${NOCTUA_OPENCV_LIBS} nlohmann_json::nlohmann_json)
