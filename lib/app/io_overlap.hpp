#pragma once
// "An output may be an input": the check every tool runs before it writes
// anything. Paths are compared by what they are, not how they are spelled: an
// existing path by device and inode (so symlinks and hard links are seen
// through), a path that does not exist yet by its canonical parent directory
// plus its file name.
#include <string>
#include <vector>

namespace noctua::app {

struct IoPlan {
  // Files and directories the run reads (images, manifests, calibrations, maps).
  std::vector<std::string> inputs;
  // Files the run reads only for its settings (--config): never written over,
  // but an output directory may hold them.
  std::vector<std::string> settings;
  // Files the run writes. The sidecar "<file>.json" of each is implied.
  std::vector<std::string> outputs;
  // Directories the run writes into (--out DIR). Each must be neither an input
  // directory nor the directory of an input file; each is locked for the run.
  std::vector<std::string> output_dirs;
  // Files the run appends to (--log-json): no input, setting or output either.
  std::vector<std::string> logs;
};

// Throws a usage Error "<tool>: <output> ... <input> ..." (one line, both paths)
// when any output, output directory or log of `plan` is, or holds, an input.
void check_no_overlap(const std::string& tool, const IoPlan& plan);

}  // namespace noctua::app
