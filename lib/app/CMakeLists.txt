# Tool scaffolding shared by every executable: CLI, logging, progress, batches.
add_library(noctua_app STATIC
  batch.cpp
  dir_lock.cpp
  io_overlap.cpp
  log.cpp
  progress.cpp
  provenance.cpp
  reproducible.cpp
  tool.cpp)
target_link_libraries(noctua_app PUBLIC noctua_io noctua_core PRIVATE CLI11::CLI11)
