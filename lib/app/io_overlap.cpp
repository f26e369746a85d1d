#include "app/io_overlap.hpp"

#include <sys/stat.h>

#include <filesystem>
#include <map>
#include <unordered_map>

#include "core/error.hpp"
#include "io/sidecar.hpp"

namespace noctua::app {
namespace {
namespace fs = std::filesystem;

// One key per file: "i<dev>:<ino>" when it exists, else "p<canonical parent>/<name>".
class Identities {
 public:
  struct Id {
    std::string key;
    bool exists = false, dir = false;
  };
  Id operator()(const std::string& path) {
    Id id;
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0) {
      id.exists = true;
      id.dir = S_ISDIR(st.st_mode);
      id.key = "i" + std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
      return id;
    }
    fs::path p(path);
    if (p.filename().empty()) p = p.parent_path();  // "dir/"
    const std::string parent = p.parent_path().empty() ? "." : p.parent_path().string();
    auto it = parents_.find(parent);
    if (it == parents_.end()) {
      std::error_code ec;
      fs::path c = fs::weakly_canonical(fs::absolute(parent, ec), ec);
      it = parents_.emplace(parent, ec ? parent : c.string()).first;
    }
    id.key = "p" + (fs::path(it->second) / p.filename()).string();
    return id;
  }

 private:
  std::unordered_map<std::string, std::string> parents_;  // canonical form of each parent seen
};

std::string dir_of(const std::string& file) {
  const fs::path p = fs::path(file).parent_path();
  return p.empty() ? "." : p.string();
}

}  // namespace

void check_no_overlap(const std::string& tool, const IoPlan& plan) {
  Identities id;
  std::unordered_map<std::string, std::string> read;     // key -> the input (or setting) as given
  std::unordered_map<std::string, std::string> holders;  // key of a directory -> an input it is or holds
  auto add_input = [&](const std::string& p, bool data) {
    const auto i = id(p);
    read.emplace(i.key, p);
    if (!data) return;
    holders.emplace(i.dir ? i.key : id(dir_of(p)).key, p);
    // A sidecar beside an input is read with it (camera model, encoding).
    if (i.exists && !i.dir) {
      const std::string side = io::sidecar_path(p);
      if (const auto s = id(side); s.exists) read.emplace(s.key, side);
    }
  };
  for (const auto& p : plan.inputs) add_input(p, true);
  for (const auto& p : plan.settings) add_input(p, false);
  auto input_of = [&](const std::string& p) -> const std::string* {
    auto it = read.find(id(p).key);
    return it == read.end() ? nullptr : &it->second;
  };
  auto fail = [&](const std::string& what) {
    throw Error(ExitCode::kUsage, tool + ": " + what + " (nothing was written)");
  };

  std::map<std::string, std::string> written;  // key -> output, for the logs
  for (const auto& o : plan.outputs)
    for (const std::string& f : {o, io::sidecar_path(o)}) {
      if (const std::string* in = input_of(f))
        fail("output " + f + " is an input of this run: " + *in + "; choose another output");
      written.emplace(id(f).key, f);
    }
  for (const auto& d : plan.output_dirs) {
    if (const std::string* in = input_of(d))
      fail("output directory " + d + " is an input of this run: " + *in + "; choose another output directory");
    if (auto it = holders.find(id(d).key); it != holders.end())
      fail("output directory " + d + " holds an input of this run: " + it->second +
           "; choose another output directory");
  }
  for (const auto& l : plan.logs) {
    if (const std::string* in = input_of(l))
      fail("--log-json " + l + " is an input of this run: " + *in + "; choose another log file");
    if (auto it = written.find(id(l).key); it != written.end())
      fail("--log-json " + l + " is an output of this run: " + it->second + "; choose another log file");
  }
}

}  // namespace noctua::app
