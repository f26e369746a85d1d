# cli_helpers.cpp, shared by every CLI test executable, is compiled once.
add_library(cli_helpers OBJECT cli_helpers.cpp)
target_link_libraries(cli_helpers PUBLIC noctua_io GTest::gtest)
target_compile_definitions(cli_helpers PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
noctua_add_test(cli_test SOURCES disparity_cli_test.cpp evaluate_cli_test.cpp filter_cli_test.cpp
                resume_cli_test.cpp synth_cli_test.cpp synth_raw_cli_test.cpp calibrate_cli_test.cpp rectify_cli_test.cpp
                LIBS cli_helpers noctua_io noctua_calib)
add_dependencies(cli_test noctua-disparity noctua-evaluate noctua-filter noctua-synth noctua-calibrate noctua-rectify)
# The calibrate / rectify tests share the synthetic rig of the calib unit tests.
target_include_directories(cli_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit/calib)
target_compile_definitions(cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
# The process runner of the CLI tests (timeouts, their scale and their reports).
noctua_add_test(cli_helpers_test SOURCES cli_helpers_test.cpp LIBS cli_helpers noctua_io)
target_compile_definitions(cli_helpers_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
# noctua-rig has its own executable so that it builds and runs without the stereo tools.
noctua_add_test(rig_cli_test SOURCES rig_cli_test.cpp LIBS cli_helpers noctua_io)
add_dependencies(rig_cli_test noctua-rig)
target_compile_definitions(rig_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
# The filters on a rendered noctua-synth scene (lwir-road), scored on its ground truth.
# Each suite renders the scene (2 frames, and 8 for the preset's own level; ~10-35 s on a loaded machine): slow.
noctua_add_test(filter_synth_cli_test SOURCES filter_synth_cli_test.cpp LIBS cli_helpers noctua_io noctua_eval LABELS slow)
add_dependencies(filter_synth_cli_test noctua-synth noctua-disparity noctua-filter noctua-evaluate)
target_compile_definitions(filter_synth_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
# noctua-grid has its own executable: it needs only noctua-synth and itself.
noctua_add_test(grid_cli_test SOURCES grid_cli_test.cpp LIBS cli_helpers noctua_io)
add_dependencies(grid_cli_test noctua-grid noctua-synth)
target_compile_definitions(grid_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
# noctua-calibrate --online.input: its own executable, so that it needs only noctua-calibrate.
noctua_add_test(calibrate_online_cli_test SOURCES calibrate_online_cli_test.cpp LIBS cli_helpers noctua_io noctua_calib)
add_dependencies(calibrate_online_cli_test noctua-calibrate)
target_include_directories(calibrate_online_cli_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit/calib)
target_compile_definitions(calibrate_online_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
# noctua-calibrate --online.input on noctua-synth raw rigs (turned right camera). It renders
# 3 rigs x 6 frames once (~16 s CPU) and runs the tool 3 times: slow on the shared machine.
noctua_add_test(calibrate_online_synth_cli_test SOURCES calibrate_online_synth_cli_test.cpp
                LIBS cli_helpers noctua_io noctua_calib LABELS slow)
add_dependencies(calibrate_online_synth_cli_test noctua-synth noctua-calibrate)
target_compile_definitions(calibrate_online_synth_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
# Issue 7's lwir-road must-show: synth, disparity, filter, grid, scored on the scene's
# class grid (renders 8 frames and runs four tools: minutes on the shared machine): slow.
noctua_add_test(grid_synth_cli_test SOURCES grid_synth_cli_test.cpp LIBS cli_helpers noctua_io LABELS slow)
add_dependencies(grid_synth_cli_test noctua-synth noctua-disparity noctua-filter noctua-grid)
target_compile_definitions(grid_synth_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
# Sparse vegetation vs solid obstacles on noctua-synth nir-trail (both rigs, 20 frames each,
# rendered once): the vegetation steps of lib/grid scored on the ground-truth class grid. Slow.
noctua_add_test(vegetation_synth_cli_test SOURCES vegetation_synth_cli_test.cpp
                LIBS cli_helpers noctua_io noctua_grid LABELS slow)
add_dependencies(vegetation_synth_cli_test noctua-synth noctua-disparity)
target_compile_definitions(vegetation_synth_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
# noctua-grid query on a tiny terrain map directory written by the test itself.
noctua_add_test(grid_query_cli_test SOURCES grid_query_cli_test.cpp LIBS cli_helpers noctua_io)
add_dependencies(grid_query_cli_test noctua-grid)
target_compile_definitions(grid_query_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
# noctua-calibrate's thermal front end on the bundled heated-board scene (calib-lwir, 18
# raw LWIR pairs): ~8 s CPU to render and ~40 s to detect and calibrate: slow.
noctua_add_test(calibrate_thermal_synth_cli_test SOURCES calibrate_thermal_synth_cli_test.cpp
                LIBS cli_helpers noctua_io LABELS slow)
add_dependencies(calibrate_thermal_synth_cli_test noctua-synth noctua-calibrate)
target_compile_definitions(calibrate_thermal_synth_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
# noctua-grid terrain on noctua-synth's nir-trail, scored on its ground-truth grid.
# Renders 30 frames of the half rig once (~40 s CPU): slow.
noctua_add_test(terrain_synth_cli_test SOURCES terrain_synth_cli_test.cpp LIBS cli_helpers noctua_io LABELS slow)
add_dependencies(terrain_synth_cli_test noctua-grid noctua-synth noctua-disparity noctua-filter)
target_compile_definitions(terrain_synth_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools"
                           NOCTUA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# noctua-detect on synthetic corridors rendered by the test itself: its own executable.
noctua_add_test(detect_cli_test SOURCES detect_cli_test.cpp LIBS cli_helpers noctua_io)
add_dependencies(detect_cli_test noctua-detect)
target_compile_definitions(detect_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
noctua_add_test(detect_uav_synth_cli_test SOURCES detect_uav_synth_cli_test.cpp LIBS cli_helpers noctua_io noctua_viz
                LABELS slow)
add_dependencies(detect_uav_synth_cli_test noctua-detect noctua-disparity noctua-synth)
target_compile_definitions(detect_uav_synth_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
# noctua-capture: replayed cameras (no hardware) and arv-fake-gv-camera on private loopback.
noctua_add_test(capture_cli_test SOURCES capture_replay_cli_test.cpp LIBS cli_helpers noctua_io)
add_dependencies(capture_cli_test noctua-capture)
target_compile_definitions(capture_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
# Its own executable: it moves itself into a private network namespace first thing.
# 100 pairs at 20 Hz plus a lossy and a killed camera (30-40 s): slow; the backend
# itself runs under the sanitizers in capture_aravis_test.
noctua_add_test(capture_aravis_cli_test SOURCES capture_aravis_cli_test.cpp
                LIBS cli_helpers noctua_io noctua_calib noctua_fake_gv_cameras LABELS slow)
add_dependencies(capture_aravis_cli_test noctua-capture noctua-rectify noctua-disparity)
target_include_directories(capture_aravis_cli_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit/calib)
target_compile_definitions(capture_aravis_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
# noctua-evaluate --report on a 4-frame lwir-road run (synth, disparity, filter, grid, detect),
# loaded in headless chromium (skips without it); renders 4 frames and starts chromium 3 times: slow.
noctua_add_test(report_cli_test SOURCES report_cli_test.cpp LIBS cli_helpers noctua_io LABELS slow)
add_dependencies(report_cli_test noctua-synth noctua-disparity noctua-filter noctua-grid noctua-detect noctua-evaluate)
target_compile_definitions(report_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
# Issue 10 fan-out: scripts/pipeline.sh run locally, as GNU parallel shards and as Slurm job
# arrays on a single-node cluster started on loopback (slurm-wlm, munge; as root) give
# byte-identical outputs in reproducible mode. A script test: it starts and always stops the
# daemons. Exit 77 = skipped (not root, or the packages are missing). 40-50 s at load 3:
# slow (the tools it runs are the pipeline test's).
noctua_add_script_test(fanout_cli_test TIMEOUT 300
                       COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fanout_test.sh ${CMAKE_BINARY_DIR}/tools
                       PROPERTIES SKIP_RETURN_CODE 77 LABELS slow)
# fanout_test.sh killed part-way (SIGTERM, SIGKILL of its tree, SIGKILL with the cluster's
# watcher gone; a batch job running) leaves no daemon, job or work directory. Three cluster
# starts: 25-90 s.
noctua_add_script_test(fanout_cleanup_cli_test TIMEOUT 240
                       COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fanout_cleanup_test.sh ${CMAKE_BINARY_DIR}/tools
                       PROPERTIES SKIP_RETURN_CODE 77 LABELS slow)
# scripts/pipeline.sh (issue 10) on a 4-frame lwir-road rendering: the whole preset three
# times, a shard and a failing stage (about a minute on the loaded machine): slow.
noctua_add_test(pipeline_cli_test SOURCES pipeline_cli_test.cpp LIBS cli_helpers noctua_io LABELS slow)
add_dependencies(pipeline_cli_test noctua-synth noctua-rectify noctua-disparity noctua-filter noctua-grid noctua-detect
                 noctua-evaluate)
target_compile_definitions(pipeline_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools"
                           NOCTUA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# Issue 20: no tool writes over its inputs (plain paths, symlinks, hard links, input
# directories), and --log-json only appends to a JSON-lines log. Every tool, a few runs each.
noctua_add_test(overlap_cli_test SOURCES overlap_cli_test.cpp LIBS cli_helpers noctua_io noctua_calib)
add_dependencies(overlap_cli_test noctua-rectify noctua-disparity noctua-filter noctua-evaluate noctua-grid noctua-detect
                 noctua-calibrate noctua-synth noctua-rig noctua-capture)
target_include_directories(overlap_cli_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit/calib)
target_compile_definitions(overlap_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools"
                           NOCTUA_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
# Issue 20: the output directory lock (a second writer refused, naming the holder; shards share it).
noctua_add_test(dir_lock_cli_test SOURCES dir_lock_cli_test.cpp LIBS cli_helpers noctua_io)
add_dependencies(dir_lock_cli_test noctua-disparity)
target_compile_definitions(dir_lock_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
# Issue 20's resume proof: noctua-rectify, -disparity and -filter killed after each of
# their 37 atomic writes (NOCTUA_FAULT_AFTER_WRITES) and resumed with either option set:
# about 130 tool runs, two at a time, ~80 s CPU (mostly process start-up, which the
# sanitizers would double), so labelled slow: the Release pass runs it.
noctua_add_test(resume_fault_cli_test SOURCES resume_fault_cli_test.cpp LIBS cli_helpers noctua_io noctua_calib
                LABELS slow)
add_dependencies(resume_fault_cli_test noctua-rectify noctua-disparity noctua-filter)
target_include_directories(resume_fault_cli_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit/calib)
target_compile_definitions(resume_fault_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
# Hostile inputs (issue 20): deep/huge JSON, FIFOs, bombs, bad numbers and names, through the real tools.
noctua_add_test(hostile_input_cli_test SOURCES hostile_input_cli_test.cpp LIBS cli_helpers noctua_io)
add_dependencies(hostile_input_cli_test noctua-disparity noctua-filter noctua-detect noctua-calibrate noctua-evaluate)
target_compile_definitions(hostile_input_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
