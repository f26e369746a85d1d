#pragma once
// Runs a tool's per-frame work over a sequence: --shard selection, the
// overwrite/resume decision per frame, TBB-parallel execution in a --threads
// arena, per-frame failure isolation, progress, JSON log events and a summary.
//
// A frame is complete when every one of its outputs is current (output_is_current):
// its sidecar records the run's options hash and the output's size and sha256, so an
// output replaced after its sidecar (a run killed between the two writes, possibly
// with other options) is never taken for done. --resume skips complete frames and
// redoes the others. Before any frame runs, the provably dead temporary files of
// the output directories are removed (io::remove_stale_temps); an output whose
// name begins with the temporary-file prefix, or whose sidecar's name would exceed
// NAME_MAX (255 bytes), is a usage error naming the frame. Without --resume or --overwrite an existing output is a usage
// error raised before any frame runs. When several frames run, a failing frame is
// reported and the others continue (exit code 3); when exactly one frame runs, its
// error is rethrown so a single pair behaves like a single command.
//
// Before anything is written, the outputs of the selected frames, `io` and
// --log-json are checked against the inputs of every frame and `io` (an output
// that is an input is a usage error, Tool::check_io), and `io.output_dirs` are
// locked for the run.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/io_overlap.hpp"
#include "app/tool.hpp"

namespace noctua::app {

struct BatchSpec {
  std::vector<std::string> ids;  // all frames of the sequence, in order
  // Output files of frame i, each with a sidecar (io::write_sidecar) or, for a JSON
  // output, its own "provenance" block.
  std::function<std::vector<std::string>(size_t)> outputs;
  // Files frame i reads (images, disparities, masks; not their sidecars, which
  // are implied). Optional.
  std::function<std::vector<std::string>(size_t)> inputs;
  // What the run reads and writes besides the frames: manifests, calibrations,
  // files written after the frames (a manifest of the outputs), output directories.
  IoPlan io;
  // Does frame i: reads, computes, writes every output (atomically). Returns a
  // small JSON summary of the frame (stats) for the log. Throws on failure.
  std::function<nlohmann::json(size_t)> process;
  std::string options_hash;
};

struct BatchResult {
  nlohmann::json summary;  // {"frames", "selected", "done", "skipped", "failed": [{id, error}], "seconds"}
  ExitCode code = ExitCode::kOk;
};

BatchResult run_batch(Tool& tool, const BatchSpec& spec);

// What run_batch checks: `spec.io` plus every frame's inputs and the selected
// frames' outputs. For a tool that reads frames before its batch (a pass over
// the whole sequence) and calls Tool::check_io itself first.
IoPlan batch_plan(const Tool& tool, const BatchSpec& spec);

// True when `output` exists, its sidecar's provenance.options_hash == hash and the
// sidecar describes its bytes (io::sidecar_describes); an output without a sidecar
// is current only if it is a JSON document whose own provenance.options_hash == hash.
bool output_is_current(const std::string& output, const std::string& hash);

}  // namespace noctua::app
