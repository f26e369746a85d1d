noctua_add_test(cli_test SOURCES cli_helpers.cpp disparity_cli_test.cpp evaluate_cli_test.cpp filter_cli_test.cpp
                resume_cli_test.cpp synth_cli_test.cpp synth_raw_cli_test.cpp calibrate_cli_test.cpp rectify_cli_test.cpp
                LIBS noctua_io noctua_calib)
add_dependencies(cli_test noctua-disparity noctua-evaluate noctua-filter noctua-synth noctua-calibrate noctua-rectify)
# The calibrate / rectify tests share the synthetic rig of the calib unit tests.
target_include_directories(cli_test PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit/calib)
target_compile_definitions(cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
# noctua-rig has its own executable so that it builds and runs without the stereo tools.
noctua_add_test(rig_cli_test SOURCES cli_helpers.cpp rig_cli_test.cpp LIBS noctua_io)
add_dependencies(rig_cli_test noctua-rig)
target_compile_definitions(rig_cli_test PRIVATE NOCTUA_TOOLS_DIR="${CMAKE_BINARY_DIR}/tools")
