#pragma once
// `noctua-grid query`: the largest step height and the worst class along a path
// on a terrain map directory (lib/grid/path_query.hpp; docs/noctua-grid.md).
namespace noctua::grid_tool {
int run_query(int argc, char** argv);
}
