#include "capture/sequence_writer.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <filesystem>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/image_io.hpp"
#include "io/json_file.hpp"
#include "io/png_check.hpp"
#include "io/sidecar.hpp"

namespace noctua::capture {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const char* const kTClock = "t = left camera's device timestamp [ns] * 1e-9 (seconds on the device clock)";
const char* const kRoles[2] = {"left", "right"};

bool is_frame_id(const std::string& id) {
  return !id.empty() && id.size() <= 18 && std::all_of(id.begin(), id.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::string image_rel(const std::string& role, const std::string& id) { return "raw/" + role + "/" + id + ".png"; }

void check_frame(const RawFrame& f, const std::string& role, const std::string& path) {
  const int type = f.image.type();
  if (f.image.empty() || (type != CV_8UC1 && type != CV_16UC1 && type != CV_8UC3))
    throw_runtime("", path, role + " image must be CV_8UC1, CV_16UC1 or CV_8UC3 (RGB), non-empty");
  const int max_bits = f.image.depth() == CV_8U ? 8 : 16;
  if (f.bit_depth < 1 || f.bit_depth > max_bits)
    throw_runtime("", path,
                  "bit_depth = " + std::to_string(f.bit_depth) + ": must be in [1, " + std::to_string(max_bits) +
                      "] for this image");
}

bool whole_png(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec) && io::png_ends_with_iend(path);
}

void remove_quietly(const std::string& path) {
  std::error_code ec;
  fs::remove(path, ec);
}

}  // namespace

json ResumeReport::to_json() const {
  return {{"kept", kept}, {"adopted", adopted}, {"dropped", dropped}, {"cut_lines", cut_lines},
          {"stale_temps", stale_temps}};
}

json frame_sidecar(const RawFrame& frame, const std::string& role, const std::string& pair) {
  const bool sixteen = frame.image.depth() == CV_16U;
  // "camera" is the camera-model block in every Noctua sidecar (downstream tools
  // read it as one), so the rig camera's name goes under "camera_name".
  json s = {{"camera_name", frame.camera},
            {"role", role},
            {"pair", pair},
            {"frame_id", frame.frame_id},
            {"device_ns", frame.device_ns},
            {"host_ns", frame.host_ns},
            {"pixel_format", frame.pixel_format},
            {"bit_depth", frame.bit_depth},
            {"width", frame.image.cols},
            {"height", frame.image.rows},
            // Samples are stored as delivered: no scaling, no invalid value.
            {"encoding",
             {{"type", sixteen ? "png16" : "png8"},
              {"channels", frame.image.channels() == 3 ? "rgb" : "gray"},
              {"significant_bits", frame.bit_depth},
              {"scale", 1},
              {"invalid", nullptr},
              {"units", "DN"}}}};
  if (frame.exposure_us) s["exposure_us"] = *frame.exposure_us;
  if (frame.gain_db) s["gain_db"] = *frame.gain_db;
  if (frame.temperature_c) s["temperature_c"] = *frame.temperature_c;
  return s;
}

json frame_entry(const std::string& id, const json& left, const json& right) {
  const int64_t left_ns = left.at("device_ns").get<int64_t>();
  return {{"id", id},
          {"t", static_cast<double>(left_ns) * 1e-9},
          {"left", image_rel("left", id)},
          {"right", image_rel("right", id)},
          {"left_device_ns", left_ns},
          {"right_device_ns", right.at("device_ns")},
          {"left_host_ns", left.at("host_ns")},
          {"right_host_ns", right.at("host_ns")},
          {"left_frame_id", left.at("frame_id")},
          {"right_frame_id", right.at("frame_id")}};
}

// One encoded-PNG buffer from the writer's pool for the duration of a write().
class SequenceWriter::BufferLease {
 public:
  explicit BufferLease(SequenceWriter& w) : w_(w) {
    std::lock_guard<std::mutex> lock(w_.pool_mu_);
    if (w_.pool_.empty()) {
      buf_ = std::make_unique<std::vector<unsigned char>>();
    } else {
      buf_ = std::move(w_.pool_.back());
      w_.pool_.pop_back();
    }
  }
  ~BufferLease() {
    std::lock_guard<std::mutex> lock(w_.pool_mu_);
    w_.pool_.push_back(std::move(buf_));
  }
  std::vector<unsigned char>& get() { return *buf_; }

 private:
  SequenceWriter& w_;
  std::unique_ptr<std::vector<unsigned char>> buf_;
};

SequenceWriter::SequenceWriter(std::string dir, std::string pair, json rig_block, json provenance,
                               WriterOptions options, WriterMode mode)
    : dir_(std::move(dir)), pair_(std::move(pair)), rig_(std::move(rig_block)), provenance_(std::move(provenance)),
      options_(options) {
  if (options_.png_compression < 1 || options_.png_compression > 9)
    throw_usage("", "", "png_compression", std::to_string(options_.png_compression), "must be in [1, 9]");
  if (!(options_.manifest_interval_s >= 0))
    throw_usage("", "", "manifest_interval_s", json(options_.manifest_interval_s).dump(), "must be >= 0");
  const fs::path d(dir_);
  manifest_path_ = (d / "manifest.json").string();
  journal_path_ = (d / "frames.jsonl").string();
  reserve_path_ = (d / ".noctua-reserve").string();
  if (mode == WriterMode::kResume)
    open_resume();
  else
    open_new(mode);
  for (const char* role : kRoles) io::make_parent_dirs((d / "raw" / role / "x").string());
  open_journal();
  try {
    make_reserve();
    std::lock_guard<std::mutex> lock(manifest_mu_);
    write_manifest_locked(nullptr);
  } catch (...) {
    ::close(journal_fd_);  // no destructor runs for a constructor that throws
    remove_quietly(reserve_path_);
    throw;
  }
}

SequenceWriter::~SequenceWriter() {
  if (!closed_) {
    try {
      std::lock_guard<std::mutex> lock(manifest_mu_);
      write_manifest_locked(nullptr);
    } catch (...) {
      // Best effort on an error path: the journal still lists every frame.
    }
  }
  if (journal_fd_ >= 0) ::close(journal_fd_);
  remove_quietly(reserve_path_);
}

void SequenceWriter::open_new(WriterMode mode) {
  const fs::path d(dir_);
  if (mode == WriterMode::kOverwrite) {
    auto check = [&](const fs::path& p, const std::error_code& ec) {
      if (ec) throw_runtime("", p.string(), "cannot remove the previous sequence: " + ec.message());
    };
    std::error_code ec;
    for (const std::string& p : {manifest_path_, journal_path_, reserve_path_}) fs::remove(p, ec), check(p, ec);
    for (const char* role : kRoles) fs::remove_all(d / "raw" / role, ec), check(d / "raw" / role, ec);
    if (fs::is_directory(d)) io::remove_stale_temps(dir_);
    return;
  }
  bool frames_on_disk = false;
  std::error_code ec;
  for (const char* role : kRoles)
    for (const auto& e : fs::directory_iterator(d / "raw" / role, ec))
      frames_on_disk = frames_on_disk || e.path().extension() == ".png";
  if (io::file_exists(manifest_path_) || io::file_exists(journal_path_) || frames_on_disk)
    throw_usage("", manifest_path_, "", "",
                "a sequence is already recorded in " + dir_ + " (resume or overwrite it)");
}

void SequenceWriter::open_resume() {
  const fs::path d(dir_);
  resume_.stale_temps += io::remove_stale_temps(dir_);
  for (const char* role : kRoles)
    if (fs::is_directory(d / "raw" / role)) resume_.stale_temps += io::remove_stale_temps((d / "raw" / role).string());

  std::map<std::string, json, IdLess> listed;
  if (io::file_exists(journal_path_)) {
    const std::string text = io::read_text_file(journal_path_);
    size_t start = 0;
    while (start < text.size()) {
      const size_t end = text.find('\n', start);
      if (end == std::string::npos) {  // the line a crash cut short
        ++resume_.cut_lines;
        break;
      }
      json j;
      try {
        j = io::parse_json(text.substr(start, end - start), journal_path_);
      } catch (const Error&) {  // a corrupt line counts as cut; the frame is re-listed from disk
      }
      if (j.is_object() && j.contains("id") && j["id"].is_string() && is_frame_id(j["id"].get<std::string>())) {
        const std::string id = j["id"].get<std::string>();
        listed[id] = std::move(j);
      } else {
        ++resume_.cut_lines;
      }
      start = end + 1;
    }
  }
  if (io::file_exists(manifest_path_)) {
    const json m = io::read_json_file(manifest_path_);
    if (m.contains("rig") && m["rig"] != rig_)
      throw_usage("", manifest_path_, "rig", "(recorded)",
                  "differs from the rig being recorded: overwrite the sequence or record elsewhere");
    // Normally a subset of the journal; it is the record if the journal was lost.
    if (m.contains("frames") && m["frames"].is_array())
      for (const json& f : m["frames"])
        if (f.is_object() && f.contains("id") && f["id"].is_string() && is_frame_id(f["id"].get<std::string>()))
          listed.emplace(f["id"].get<std::string>(), f);
  }
  // Frames whose files were committed but whose journal line was never written.
  std::set<std::string, IdLess> unlisted;
  std::error_code ec;
  for (const char* role : kRoles)
    for (const auto& e : fs::directory_iterator(d / "raw" / role, ec)) {
      const std::string id = e.path().stem().string();
      if (e.path().extension() == ".png" && is_frame_id(id) && !listed.count(id)) unlisted.insert(id);
    }

  auto paths = [&](const std::string& id) {
    return std::array<std::string, 2>{(d / image_rel("left", id)).string(), (d / image_rel("right", id)).string()};
  };
  auto drop = [&](const std::string& id) {
    for (const std::string& p : paths(id)) {
      remove_quietly(p);
      remove_quietly(io::sidecar_path(p));
    }
    ++resume_.dropped;
  };
  // Only the tail of each PNG is read: a crash truncates, and reading every
  // image of a long recording again would take as long as recording it.
  for (auto& [id, entry] : listed) {
    bool ok = true;
    for (const std::string& p : paths(id)) ok = ok && whole_png(p) && io::file_exists(io::sidecar_path(p));
    if (!ok) {
      drop(id);
      continue;
    }
    entries_[id] = entry.dump();
    ++resume_.kept;
  }
  for (const std::string& id : unlisted) {
    const auto p = paths(id);
    try {
      for (const std::string& f : p) io::check_png_structure(f);  // throws when cut or corrupt
      auto left = io::read_sidecar(p[0]), right = io::read_sidecar(p[1]);
      if (!left || !right || !whole_png(p[0]) || !whole_png(p[1])) throw std::runtime_error("incomplete");
      entries_[id] = frame_entry(id, *left, *right).dump();
      ++resume_.adopted;
    } catch (const std::exception&) {
      drop(id);
    }
  }
  if (!entries_.empty()) next_ = std::stoull(entries_.rbegin()->first) + 1;
  // The journal again, without cut lines and dropped frames, so that it lists
  // exactly what is on disk before anything is appended.
  std::string text;
  for (const auto& [id, line] : entries_) text += line + "\n";
  io::write_text_atomic(journal_path_, text);
}

void SequenceWriter::open_journal() {
  journal_fd_ = ::open(journal_path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (journal_fd_ < 0) io::throw_errno(journal_path_, "cannot open the journal", errno);
  struct stat st {};
  if (::fstat(journal_fd_, &st) != 0) io::throw_errno(journal_path_, "cannot open the journal", errno);
  journal_size_ = static_cast<uint64_t>(st.st_size);
}

void SequenceWriter::make_reserve() {
  if (options_.reserve_bytes == 0) return;
  grow_reserve(options_.reserve_bytes, true);
}

// Holds `bytes` in the reserve file. At open a failure throws; later a reserve
// that cannot grow stays as it was (the disk is filling: the next write says so).
void SequenceWriter::grow_reserve(uint64_t bytes, bool must) {
  const int fd = ::open(reserve_path_.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  int err = fd < 0 ? errno : ::posix_fallocate(fd, 0, static_cast<off_t>(bytes));
  if (fd >= 0) ::close(fd);
  if (err == 0) {
    reserve_size_ = bytes;
  } else if (must) {
    remove_quietly(reserve_path_);
    io::throw_errno(reserve_path_, "cannot reserve " + std::to_string(bytes) + " bytes for the final manifest", err);
  }
}

void SequenceWriter::release_reserve() {
  std::lock_guard<std::mutex> lock(manifest_mu_);
  remove_quietly(reserve_path_);
  reserve_size_ = 0;
}

void SequenceWriter::stop_on_disk_full() {
  if (!disk_full_.exchange(true)) release_reserve();
}

std::string SequenceWriter::next_id() {
  const uint64_t n = next_++;
  std::string s = std::to_string(n);
  return s.size() >= 6 ? s : std::string(6 - s.size(), '0') + s;
}

size_t SequenceWriter::frames() const {
  std::lock_guard<std::mutex> lock(journal_mu_);
  return entries_.size();
}

void SequenceWriter::check_running(const std::string& id) const {
  if (disk_full_) throw io::DiskFull(format_message("", dir_, "", "", "disk full: frame " + id + " not written (the writer stopped)"));
  if (closed_) throw_runtime("", dir_, "frame " + id + " written after close()");
}

void SequenceWriter::write(const std::string& id, const FramePair& pair) {
  check_running(id);
  if (!is_frame_id(id)) throw_runtime("", dir_, "frame id \"" + id + "\" is not one of next_id()'s");
  const fs::path d(dir_);
  const RawFrame* frames[2] = {&pair.left, &pair.right};
  for (int i = 0; i < 2; ++i) check_frame(*frames[i], kRoles[i], (d / image_rel(kRoles[i], id)).string());
  {
    std::lock_guard<std::mutex> lock(journal_mu_);
    if (entries_.count(id) || !in_flight_.insert(id).second)
      throw_runtime("", dir_, "frame " + id + " is written twice");
  }
  struct InFlight {
    SequenceWriter& w;
    const std::string& id;
    ~InFlight() {
      std::lock_guard<std::mutex> lock(w.journal_mu_);
      w.in_flight_.erase(id);
    }
  } in_flight{*this, id};

  std::vector<std::string> committed;  // removed again if the frame fails
  try {
    json sidecars[2];
    BufferLease buf(*this);
    for (int i = 0; i < 2; ++i) {
      const std::string png = (d / image_rel(kRoles[i], id)).string();
      check_running(id);  // another thread filled the disk: leave the reserve alone
      io::encode_png(frames[i]->image, options_.png_compression, buf.get(), png);
      io::write_bytes_atomic(png, buf.get().data(), buf.get().size());
      committed.push_back(png);
      bytes_written_ += buf.get().size();
      sidecars[i] = frame_sidecar(*frames[i], kRoles[i], pair_);
      io::write_sidecar(png, sidecars[i]);
      committed.push_back(io::sidecar_path(png));
      std::error_code ec;
      bytes_written_ += fs::file_size(committed.back(), ec);
    }
    append_journal(id, frame_entry(id, sidecars[0], sidecars[1]).dump());
  } catch (const io::DiskFull&) {
    rollback(committed);
    stop_on_disk_full();
    throw;
  } catch (...) {
    rollback(committed);
    throw;
  }
  maybe_write_manifest();
}

void SequenceWriter::rollback(const std::vector<std::string>& committed) {
  for (auto it = committed.rbegin(); it != committed.rend(); ++it) remove_quietly(*it);
}

void SequenceWriter::append_journal(const std::string& id, const std::string& entry) {
  const std::string line = entry + "\n";
  std::lock_guard<std::mutex> lock(journal_mu_);
  check_running(id);
  size_t done = 0;
  int err = 0;
  // One write(2) normally; a short write (the disk filling) is continued to learn
  // the error, and a line that stays short is cut off again below.
  while (done < line.size() && err == 0) {
    const ssize_t n = ::write(journal_fd_, line.data() + done, line.size() - done);
    if (n > 0)
      done += static_cast<size_t>(n);
    else if (n < 0 && errno != EINTR)
      err = errno;
    else if (n == 0)
      err = EIO;
  }
  if (err != 0) {
    if (done > 0 && ::ftruncate(journal_fd_, static_cast<off_t>(journal_size_)) != 0) {
      // Cannot cut the partial line: resume ignores it (no newline).
    }
    io::throw_errno(journal_path_, "cannot append frame " + id, err);
  }
  journal_size_ += line.size();
  bytes_written_ += line.size();
  entries_[id] = entry;
}

void SequenceWriter::maybe_write_manifest() {
  bool full = false;
  {
    std::unique_lock<std::mutex> lock(manifest_mu_, std::try_to_lock);
    // Another thread is rewriting it: that rewrite or a later one lists this frame.
    if (!lock.owns_lock()) return;
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_manifest_).count() < options_.manifest_interval_s) return;
    try {
      write_manifest_locked(nullptr);
    } catch (const io::DiskFull&) {
      full = true;
    } catch (const Error&) {
      // Retried at the next interval and by close(); the frame is journaled.
    }
  }
  if (full) stop_on_disk_full();
}

void SequenceWriter::write_manifest_locked(const json* summary) {
  json capture = {{"complete", summary != nullptr}, {"bytes_written", bytes_written_.load()}};
  if (resume_.kept + resume_.adopted + resume_.dropped + resume_.cut_lines > 0) capture["resumed"] = resume_.to_json();
  if (summary && summary->is_object())
    for (const auto& [k, v] : summary->items())
      if (k != "complete") capture[k] = v;
  std::string& t = manifest_text_;
  t.clear();
  t += "{\n  \"version\": 1,\n  \"t_clock\": " + json(kTClock).dump() + ",\n  \"rig\": " + rig_.dump() +
       ",\n  \"provenance\": " + provenance_.dump() + ",\n  \"frames\": [";
  {
    std::lock_guard<std::mutex> lock(journal_mu_);
    capture["frames"] = entries_.size();
    bool first = true;
    for (const auto& [id, line] : entries_) {
      t += first ? "\n    " : ",\n    ";
      t += line;
      first = false;
    }
  }
  t += "\n  ],\n  \"capture\": " + capture.dump() + "\n}\n";
  io::write_bytes_atomic(manifest_path_, t.data(), t.size());
  last_manifest_ = std::chrono::steady_clock::now();
  // The next rewrite needs room for a second copy beside the current one.
  if (reserve_size_ > 0 && 2 * t.size() > reserve_size_) grow_reserve(2 * t.size(), false);
}

void SequenceWriter::close(const json& capture_summary) {
  if (closed_) throw_runtime("", dir_, "close() called twice");
  closed_ = true;
  {
    std::lock_guard<std::mutex> lock(manifest_mu_);
    try {
      write_manifest_locked(&capture_summary);
    } catch (const io::DiskFull&) {
      // The reserve is what makes this second attempt fit.
      remove_quietly(reserve_path_);
      reserve_size_ = 0;
      write_manifest_locked(&capture_summary);
    }
  }
  {
    // A write() racing close() (against the contract) is refused under this lock.
    std::lock_guard<std::mutex> lock(journal_mu_);
    ::close(journal_fd_);
    journal_fd_ = -1;
  }
  std::lock_guard<std::mutex> lock(manifest_mu_);
  remove_quietly(reserve_path_);
  reserve_size_ = 0;
}

}  // namespace noctua::capture
