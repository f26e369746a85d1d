#pragma once
// `noctua-grid terrain`: the LS3-style terrain map of a disparity sequence.
namespace noctua::grid_tool {
int run_terrain(int argc, char** argv);
}
