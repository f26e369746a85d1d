// Issue 20's resume proof. A run is killed right after each of its atomic writes in
// turn (NOCTUA_FAULT_AFTER_WRITES, lib/io/atomic_file.hpp), then resumed; the outputs
// must equal an uninterrupted run's: images byte for byte, sidecars and manifests
// except their timing keys. For noctua-rectify, noctua-disparity and noctua-filter on
// a 3-frame sequence, with two option sets A and B:
//  - A's outputs, overwritten by B killed after write n, resumed with A and
//    (separately) with B: each gives that set's uninterrupted result, so no output
//    of one set is ever kept as the other's (an image written after its sidecar);
//  - A killed after write n on an empty directory, resumed with A (every fourth n:
//    the B runs above already resume a run of their own set).
// Every n from 1 until B's run is no longer killed, so every write point is tried.
// About 130 short runs of the tools (each mostly process start-up), two at a time.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <functional>
#include <thread>

#include "calib/calibration_json.hpp"
#include "cli_helpers.hpp"
#include "synthetic_rig.hpp"

namespace noctua::cli_test {
namespace {
using nlohmann::json;
namespace fs = std::filesystem;

// Every file under dir, relative, sorted.
std::vector<std::string> tree(const std::string& dir) {
  std::vector<std::string> files;
  if (!fs::exists(dir)) return files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(fs::relative(e.path(), dir).string());
  std::sort(files.begin(), files.end());
  return files;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
  return s;
}

// The files of `got` equal those of `want`: images byte for byte, JSON without its
// timing keys, once the paths of got's run (`got_out`) are read as want's (`want_out`).
::testing::AssertionResult same_tree(const std::string& got, const std::string& want, const std::string& got_out,
                                     const std::string& want_out) {
  const auto names = tree(got);
  if (names != tree(want)) {
    std::string g, w;
    for (const auto& n : names) g += " " + n;
    for (const auto& n : tree(want)) w += " " + n;
    return ::testing::AssertionFailure() << "files differ:\n got:" << g << "\nwant:" << w;
  }
  for (const auto& n : names) {
    const std::string a = got + "/" + n, b = want + "/" + n;
    if (fs::path(n).extension() == ".json") {
      const std::string text = replace_all(read_file(a), got_out, want_out);
      if (without_timing(json::parse(text)) != without_timing(read_json(b)))
        return ::testing::AssertionFailure() << n << " differs:\n" << text << "\nwant:\n" << read_file(b);
    } else if (auto same = same_bytes(a, b); !same) {
      return same << " (" << n << ")";
    }
  }
  return ::testing::AssertionSuccess();
}

void copy_tree(const std::string& from, const std::string& to) {
  fs::remove_all(to);
  fs::create_directories(fs::path(to).parent_path());
  fs::copy(from, to, fs::copy_options::recursive);
}

// The tool with NOCTUA_FAULT_AFTER_WRITES=n (0: none) in its environment only
// (through env(1), which execs the tool: its exit status is the tool's).
RunResult run_faulted(const std::string& tool, const std::vector<std::string>& args, int n) {
  std::vector<std::string> argv{"/usr/bin/env", "NOCTUA_FAULT_AFTER_WRITES=" + std::to_string(n), tool_path(tool)};
  argv.insert(argv.end(), args.begin(), args.end());
  return run(argv);
}

std::vector<std::string> plus(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Runs body(0..count-1) on two threads: the trials are independent processes, and
// start-up dominates each, so two keep both cores of the CI machine busy.
void for_each_parallel(int count, const std::function<void(int)>& body) {
  std::atomic<int> next{0};
  auto worker = [&] {
    for (int i = next++; i < count; i = next++) body(i);
  };
  std::thread other(worker);
  worker();
  other.join();
}

// Arguments of a run of option set A (b = false) or B writing into `out`; --threads 1
// is added, so that the n-th write is the same write in every run.
using Args = std::function<std::vector<std::string>(const std::string& out, bool b)>;

// The proof for one tool; `name` names its output directory.
void prove_resume(const TempDir& dir, const std::string& tool, const std::string& name, const Args& args_of) {
  auto args = [&](const std::string& out, bool b) { return plus(args_of(out, b), {"--threads", "1"}); };
  const std::string ref_out = dir / (tool + "/" + name);
  std::string ref[2];
  for (int b = 0; b < 2; ++b) {
    fs::remove_all(ref_out);
    RunResult r = run_tool(tool, args(ref_out, b));
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    ref[b] = dir / (tool + (b ? ".ref-b" : ".ref-a"));
    copy_tree(ref_out, ref[b]);
  }
  ASSERT_FALSE(same_tree(ref[0], ref[1], ref_out, ref_out)) << tool << ": options A and B must give different outputs";
  // Each output and each sidecar is one atomic write.
  const int writes = static_cast<int>(tree(ref[1]).size());
  ASSERT_GE(writes, 6) << tool << ": 3 frames, an output and a sidecar each";

  // Trial n in its own directory; n = writes + 1 is the run that is not killed.
  for_each_parallel(writes + 1, [&](int i) {
    const int n = i + 1;
    const std::string work = dir / (tool + ".trial-" + std::to_string(n)), out = work + "/" + name;
    auto resumes_to = [&](bool b, const std::string& what) {
      RunResult r = run_tool(tool, plus(args(out, b), {"--resume"}));
      ASSERT_EQ(r.exit_code, 0) << what << "\n" << r.describe();
      EXPECT_TRUE(same_tree(out, ref[b], out, ref_out)) << what;
    };
    const std::string at = tool + ": B --overwrite over A's outputs, killed after write " + std::to_string(n);
    copy_tree(ref[0], out);
    RunResult k = run_faulted(tool, plus(args(out, true), {"--overwrite"}), n);
    if (n > writes) {
      ASSERT_EQ(k.exit_code, 0) << tool << ": more than " << writes << " writes\n" << k.describe();
      EXPECT_TRUE(same_tree(out, ref[1], out, ref_out)) << at;
      return;
    }
    ASSERT_EQ(k.exit_code, 128 + SIGKILL) << at << "\n" << k.describe();
    ASSERT_TRUE(contains(k.err, "fault injection: killed after atomic write " + std::to_string(n) + ": ")) << k.err;
    copy_tree(out, work + "/snapshot");
    resumes_to(false, at + ", resumed with A");
    copy_tree(work + "/snapshot", out);
    resumes_to(true, at + ", resumed with B");
    if (n % 4 == 1) {
      fs::remove_all(out);
      RunResult fresh = run_faulted(tool, args(out, false), n);
      ASSERT_EQ(fresh.exit_code, 128 + SIGKILL) << tool << ": A not killed after write " << n << "\n"
                                                << fresh.describe();
      resumes_to(false, tool + ": A killed after write " + std::to_string(n) + ", resumed with A");
    }
    fs::remove_all(work);
  });
  std::cout << "[ note     ] " << tool << ": " << writes << " write points, each killed and resumed\n";
}

TEST(resume_fault_cli_test, Rectify) {
  TempDir dir;
  const auto rig = calib::synth::truth_rig();
  write_file(dir / "rig.json", calib::calibration_to_json(rig).dump(2));
  write_sequence(dir / "raw", 3, calib::synth::kW, calib::synth::kH, 7);
  prove_resume(dir, "noctua-rectify", "rect", [&](const std::string& out, bool b) {
    return plus({"--left", dir / "raw/left/*.png", "--right", dir / "raw/right/*.png", "--calibration",
                 dir / "rig.json", "--out", out, "--level", "2", "--set", "verify=false"},
                b ? std::vector<std::string>{"--alpha", "1"} : std::vector<std::string>{});
  });
}

TEST(resume_fault_cli_test, DisparityAndFilter) {
  TempDir dir;
  write_sequence(dir.path(), 3, 64, 48, 3);
  prove_resume(dir, "noctua-disparity", "disp", [&](const std::string& out, bool b) {
    return plus({"--left", dir / "left/*.png", "--right", dir / "right/*.png", "--out", out, "--max_disparity", "16"},
                b ? std::vector<std::string>{"--sgbm.P1", "150"} : std::vector<std::string>{});
  });
  // The filter reads A's disparities and writes three outputs and sidecars per frame.
  const std::string disp = dir / "noctua-disparity.ref-a";
  prove_resume(dir, "noctua-filter", "filt", [&](const std::string& out, bool b) {
    return plus({"--input", disp, "--out", out, "--chain", "blob,median"},
                b ? std::vector<std::string>{"--blob.min_area_px", "3"} : std::vector<std::string>{});
  });
}

}  // namespace
}  // namespace noctua::cli_test
