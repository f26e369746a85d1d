#include "cli_helpers.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "app/provenance.hpp"
#include "io/image_io.hpp"

namespace noctua::cli_test {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A runaway tool (e.g. a parser looping on bad input) is killed when its process
// group holds more than this much resident memory, so that it fails its test
// instead of taking the shared CI machine's memory. Real runs here stay under 200 MiB.
// The tools run instrumented in the sanitizer build, where shadow memory
// multiplies the resident size.
#if defined(NOCTUA_SANITIZED)  // the test code itself is not instrumented
constexpr long kMaxResidentBytes = 4096L << 20;
#else
constexpr long kMaxResidentBytes = 512L << 20;
#endif

struct GroupUsage {
  long resident_bytes = 0;
  double cpu_s = 0;  // user + system, with the children each process has reaped
};

// What every process in process group `pgrp` holds and has used.
GroupUsage group_usage(pid_t pgrp) {
  GroupUsage u;
  const long page = ::sysconf(_SC_PAGESIZE);
  const double tick = static_cast<double>(::sysconf(_SC_CLK_TCK));
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    std::string name = e.path().filename().string();
    if (name.empty() || !std::isdigit(static_cast<unsigned char>(name[0]))) continue;
    std::string stat = read_file("/proc/" + name + "/stat");
    size_t close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 2));
    std::string state;
    long ppid = 0, group = 0;
    rest >> state >> ppid >> group;
    if (group != pgrp) continue;
    // Fields 6..13 of stat (session .. majflt), then utime stime cutime cstime.
    long skip = 0, utime = 0, stime = 0, cutime = 0, cstime = 0;
    for (int i = 0; i < 8; ++i) rest >> skip;
    rest >> utime >> stime >> cutime >> cstime;
    u.cpu_s += (utime + stime + cutime + cstime) / tick;
    std::istringstream statm(read_file("/proc/" + name + "/statm"));
    long size = 0, resident = 0;
    statm >> size >> resident;
    u.resident_bytes += resident * page;
  }
  return u;
}

double load_average() {
  double load = 0;
  std::istringstream(read_file("/proc/loadavg")) >> load;
  return load;
}

// Why a child ran out of time, so that a loaded machine is told from a hang:
// a hung child used no CPU, a starved one some while the load exceeded the CPUs.
std::string timeout_report(double wall_s, double cpu_s) {
  const double load = load_average();
  const long cpus = std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN));
  char buf[256];
  std::snprintf(buf, sizeof buf, "; it used %.1f s of CPU in %.1f s; load average %.1f on %ld CPUs", cpu_s, wall_s,
                load, cpus);
  std::string why = buf;
  // Even at load 15 on 2 CPUs a runnable child gets ~1/8 of a CPU; a blocked one gets none.
  if (cpu_s < 0.02 * wall_s)
    why += ": it waited without computing (a hang: a blocking read, a lock, a lost child)";
  else if (load > cpus && cpu_s < 0.5 * wall_s)
    why += ": it was starved on an overloaded machine (raise NOCTUA_TEST_TIMEOUT_SCALE)";
  else
    why += ": it computed all along (an endless loop, or far slower than it should be)";
  return why;
}

[[noreturn]] void child_exec(const std::vector<std::string>& argv, const std::string& in, const std::string& out,
                             const std::string& err) {
  auto redirect = [](const std::string& path, int flags, int target) {
    int fd = ::open(path.c_str(), flags, 0644);
    if (fd < 0 || ::dup2(fd, target) < 0) ::_exit(126);
    ::close(fd);
  };
  ::setpgid(0, 0);  // its own process group, so that a watchdog can end a whole pipeline
  redirect(in, O_RDONLY, 0);
  redirect(out, O_WRONLY | O_CREAT | O_TRUNC, 1);
  redirect(err, O_WRONLY | O_CREAT | O_TRUNC, 2);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  ::execv(args[0], args.data());
  ::_exit(127);
}

int decode_status(int status, int* sig) {
  if (WIFSIGNALED(status)) {
    if (sig) *sig = WTERMSIG(status);
    return 128 + WTERMSIG(status);
  }
  return WEXITSTATUS(status);
}

std::string scratch_root() {
  const char* t = std::getenv("TMPDIR");
  return t && *t ? t : "/tmp";
}

}  // namespace

json RunResult::json() const {
  try {
    return nlohmann::json::parse(out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "stdout is not JSON (" << e.what() << "):\n" << describe();
    return nullptr;
  }
}

std::vector<std::string> RunResult::err_lines() const {
  std::vector<std::string> lines;
  std::istringstream s(err);
  for (std::string l; std::getline(s, l);)
    if (!l.empty()) lines.push_back(l);
  return lines;
}

std::string RunResult::describe() const {
  std::string o = out.size() > 2000 ? out.substr(0, 2000) + "..." : out;
  return "exit=" + std::to_string(exit_code) + (signal ? " (signal " + std::to_string(signal) + ")" : "") +
         "\n--- stdout:\n" + o + "\n--- stderr:\n" + err;
}

double timeout_scale() {
  static const double scale = [] {
    const char* v = std::getenv("NOCTUA_TEST_TIMEOUT_SCALE");
    if (!v || !*v) return 1.0;
    char* end = nullptr;
    const double s = std::strtod(v, &end);
    if (*end != '\0' || !(s > 0) || s > 1000)
      throw std::runtime_error(std::string("NOCTUA_TEST_TIMEOUT_SCALE = ") + v + ": give a number in (0, 1000]");
    return s;
  }();
  return scale;
}

std::string tool_path(const std::string& name) { return std::string(NOCTUA_TOOLS_DIR) + "/" + name; }

RunResult run(const std::vector<std::string>& argv, const std::string& stdin_path, int timeout_s,
              long max_resident_mib) {
  const long max_resident = max_resident_mib > 0 ? max_resident_mib << 20 : kMaxResidentBytes;
  TempDir io;
  std::string out = io / "stdout", err = io / "stderr";
  pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) child_exec(argv, stdin_path, out, err);
  RunResult r;
  int status = 0;
  ::setpgid(pid, pid);  // also here: whichever of parent and child runs first
  const auto started = std::chrono::steady_clock::now();
  const double limit_s = timeout_s * timeout_scale();
  double allowed_s = limit_s;
  for (int polls = 1;; ++polls) {
    pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) throw std::runtime_error("waitpid failed");
    std::string why;
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (wall_s > allowed_s) {
      const double cpu_s = group_usage(pid).cpu_s;
      // A starved child on an overloaded machine gets up to three times its
      // limit: load is not a failure of the tool. A hang still ends.
      if (load_average() > std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN)) && cpu_s < 0.5 * wall_s &&
          allowed_s < 3 * limit_s) {
        allowed_s += limit_s;
        continue;
      }
      char limit[128];
      std::snprintf(limit, sizeof limit, "%.0f s (%d s x NOCTUA_TEST_TIMEOUT_SCALE %g%s)", allowed_s, timeout_s,
                    timeout_scale(), allowed_s > limit_s ? ", extended for the load" : "");
      why = "did not finish within " + std::string(limit) + timeout_report(wall_s, cpu_s);
    }
    if (polls % 20 == 0 && group_usage(pid).resident_bytes > max_resident)
      why = "used more than " + std::to_string(max_resident >> 20) + " MiB of memory";
    if (!why.empty()) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      ADD_FAILURE() << argv[0] << " " << why << "; killed";
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.exit_code = decode_status(status, &r.signal);
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

RunResult run_shell(const std::string& command, int timeout_s) {
  return run({"/bin/sh", "-c", command}, "/dev/null", timeout_s);
}

RunResult run_tool(const std::string& tool, const std::vector<std::string>& args) {
  std::vector<std::string> argv{tool_path(tool)};
  argv.insert(argv.end(), args.begin(), args.end());
  return run(argv);
}

pid_t spawn(const std::vector<std::string>& argv, const std::string& out_file, const std::string& err_file) {
  pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) child_exec(argv, "/dev/null", out_file, err_file);
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw std::runtime_error("waitpid failed");
  return decode_status(status, nullptr);
}

TempDir::TempDir() {
  std::string tmpl = scratch_root() + "/noctua-cli-XXXXXX";
  if (!::mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed under " + scratch_root());
  path_ = tmpl;
}

TempDir::~TempDir() {
  if (std::getenv("NOCTUA_KEEP_TEST_DIRS")) return;
  std::error_code ec;
  fs::remove_all(path_, ec);
}

cv::Mat texture(int width, int height, uint64_t seed) {
  cv::Mat img(height, width, CV_8UC1);
  cv::RNG rng(seed);
  rng.fill(img, cv::RNG::UNIFORM, 0, 256);  // cv::randu, with our own seeded generator
  cv::GaussianBlur(img, img, cv::Size(3, 3), 0.8, 0.8, cv::BORDER_REFLECT);
  return img;
}

StereoPair write_pair(const std::string& dir, const std::string& left_name, const std::string& right_name, int width,
                      int height, int disparity, uint64_t seed) {
  cv::Mat wide = texture(width + disparity, height, seed);
  StereoPair p{dir + "/" + left_name, dir + "/" + right_name};
  fs::create_directories(fs::path(p.left).parent_path());
  fs::create_directories(fs::path(p.right).parent_path());
  // left(x) = wide(x), right(x) = wide(x + d)  =>  right(x - d) = left(x).
  cv::Mat left = wide(cv::Rect(0, 0, width, height)).clone();
  cv::Mat right = wide(cv::Rect(disparity, 0, width, height)).clone();
  if (!cv::imwrite(p.left, left) || !cv::imwrite(p.right, right))
    throw std::runtime_error("cannot write test images in " + dir);
  return p;
}

std::vector<std::string> write_sequence(const std::string& dir, int n, int width, int height, uint64_t seed) {
  std::vector<std::string> ids;
  for (int i = 0; i < n; ++i) {
    char id[16];
    std::snprintf(id, sizeof id, "%03d", i);
    write_pair(dir, std::string("left/") + id + ".png", std::string("right/") + id + ".png", width, height, 4 + i % 7,
               seed + static_cast<uint64_t>(i));
    ids.push_back(id);
  }
  return ids;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_file(const std::string& path, const std::string& bytes) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  if (!out) throw std::runtime_error("cannot write " + path);
}

bool exists(const std::string& path) {
  std::error_code ec;
  return fs::exists(path, ec);
}

std::vector<std::string> list_dir(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file()) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

json read_json(const std::string& path) {
  try {
    return json::parse(read_file(path));
  } catch (const std::exception& e) {
    ADD_FAILURE() << path << " is not JSON: " << e.what();
    return nullptr;
  }
}

json without_timing(const json& j) {
  if (j.is_array()) {
    json a = json::array();
    for (const auto& v : j) a.push_back(without_timing(v));
    return a;
  }
  if (!j.is_object()) return j;
  json o = json::object();
  for (auto it = j.begin(); it != j.end(); ++it) {
    const auto& keys = app::kTimingKeys;
    if (std::find(keys.begin(), keys.end(), it.key()) != keys.end()) continue;
    o[it.key()] = without_timing(*it);
  }
  return o;
}

std::vector<std::string> dotted_keys(const json& j, const std::string& prefix) {
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) {
    std::string k = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object()) {
      auto sub = dotted_keys(*it, k);
      keys.insert(keys.end(), sub.begin(), sub.end());
    } else {
      keys.push_back(k);
    }
  }
  return keys;
}

bool contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

std::vector<std::string> error_lines(const RunResult& r) {
  // noctua-evaluate's metrics table ("frame  bad-1 ..." and one row per frame) is
  // human output on stderr, not part of an error message.
  static const std::regex table_row(
      R"(^(frame|.*\S)( +(-?[0-9]+\.[0-9]+|-?nan|bad-1|bad-2|invalid|totbad-2|avgerr|D1-all|density)){7}$)");
  std::vector<std::string> lines;
  for (const auto& l : r.err_lines())
    if (!std::regex_match(l, table_row)) lines.push_back(l);
  return lines;
}

void expect_one_line_naming(const RunResult& r, const std::vector<std::string>& needles) {
  auto lines = error_lines(r);
  EXPECT_EQ(lines.size(), 1u) << "expected a one-line error\n" << r.describe();
  for (const auto& n : needles)
    EXPECT_TRUE(contains(r.err, n)) << "stderr does not name '" << n << "'\n" << r.describe();
  for (const char* crash : {"terminate called", "std::bad_alloc", "Assertion", "Aborted"})
    EXPECT_FALSE(contains(r.err, crash)) << r.describe();
  EXPECT_NE(r.signal, SIGABRT) << r.describe();
  EXPECT_NE(r.signal, SIGSEGV) << r.describe();
}

::testing::AssertionResult same_bytes(const std::string& a, const std::string& b) {
  if (!exists(a) || !exists(b)) return ::testing::AssertionFailure() << (exists(a) ? b : a) << " does not exist";
  std::string x = read_file(a), y = read_file(b);
  if (x == y) return ::testing::AssertionSuccess();
  size_t at = 0;
  while (at < x.size() && at < y.size() && x[at] == y[at]) ++at;
  auto f = ::testing::AssertionFailure();
  f << a << " (" << x.size() << " bytes) and " << b << " (" << y.size() << " bytes) first differ at byte " << at;
  auto decode = [](const std::string& path) {
    try {
      return io::read_image(path);
    } catch (const std::exception&) {
      return cv::Mat();
    }
  };
  cv::Mat p = decode(a), q = decode(b);
  if (!p.empty() && !q.empty() && p.size() == q.size() && p.type() == q.type()) {
    cv::Mat pb(1, static_cast<int>(p.total() * p.elemSize()), CV_8U, p.data);
    cv::Mat qb(1, static_cast<int>(q.total() * q.elemSize()), CV_8U, q.data);
    bool pixels_equal = cv::countNonZero(pb != qb) == 0;
    f << (pixels_equal ? "; the decoded pixels are identical: the files differ in metadata"
                       : "; the decoded pixels differ");
    size_t date = x.find("capDate");
    if (pixels_equal && date != std::string::npos && at >= date && at < date + 40)
      f << " (the EXR header's capDate timestamp)";
  }
  return f;
}

std::string help_entry(const std::string& help, const std::string& key) {
  // The flag at the start of an entry: "  --key TYPE  ..." or "  -h,--key ...".
  std::regex flag("\n  (-[a-zA-Z],)?--" + std::regex_replace(key, std::regex(R"([.\-])"), R"(\$&)") + "( |\n)");
  std::smatch m;
  if (!std::regex_search(help, m, flag)) return "";
  size_t start = m.position(0) + 1;
  size_t end = std::min(help.find("\n  -", start), help.find("\n\n", start));
  return help.substr(start, end == std::string::npos ? std::string::npos : end - start);
}

}  // namespace noctua::cli_test
