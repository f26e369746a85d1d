# Rig design: triangulation accuracy, range fields, stopping distance, tables and
# SVG plots (lib/viz). Pure functions over a parsed rig description; no files (the tool reads
# and writes them), so it needs only core.
add_library(noctua_rig STATIC
  checks.cpp
  depth_accuracy.cpp
  rig_analysis.cpp
  rig_description.cpp
  rig_plots.cpp
  rig_tables.cpp
  stopping.cpp)
target_link_libraries(noctua_rig PUBLIC noctua_core noctua_viz nlohmann_json::nlohmann_json)
