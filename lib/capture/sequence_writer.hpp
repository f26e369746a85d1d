#pragma once
// The recorder's disk side: one writer per rig pair, writing the pair's sequence
// directory DIR so that at every moment what DIR lists is what DIR holds.
//
//   DIR/manifest.json        {"version": 1, "t_clock", "frames": [{"id", "t", "left", "right", ...}],
//                             "rig", "capture": {"complete", "frames", "bytes_written", ...}, "provenance"}
//   DIR/frames.jsonl         journal: one line per frame fully on disk, in the order finished
//   DIR/raw/left/<id>.png    + <id>.png.json (per-frame sidecar)
//   DIR/raw/right/<id>.png   + <id>.png.json
//   DIR/.noctua-reserve      space held back for the final manifest (removed by close())
//
// One frame: both PNGs and both sidecars are written to temporary siblings and
// renamed into place, then ONE journal line is appended with a single write(2)
// (a crash leaves the line whole or cut, never interleaved), then the manifest
// is rewritten atomically when manifest_interval_s has passed. So the manifest
// never lists a frame that is not fully on disk; the journal is the per-frame
// record (rewriting the manifest for every frame would be O(n^2) over a long run).
// io::read_manifest reads the manifest: noctua-rectify and noctua-disparity take
// the sequence as it is.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "capture/raw_frame.hpp"

namespace noctua::capture {

struct FramePair {
  RawFrame left, right;
};

struct WriterOptions {
  int png_compression = 1;           // zlib level 1..9: 1 is ~3x faster than 6 and as lossless
  double manifest_interval_s = 1.0;  // manifest.json rewritten at most this often (and at close); >= 0
  // Bytes held in DIR/.noctua-reserve from open on, released at the first "disk
  // full" so that close() can still write the final manifest. Grows to twice the
  // manifest's size as the sequence grows (the manifest is rewritten beside itself).
  uint64_t reserve_bytes = 8u << 20;
};

enum class WriterMode {
  kNew,        // DIR must hold no sequence (manifest, journal or raw frames)
  kResume,     // continue a sequence, after dropping what a crash left broken
  kOverwrite,  // remove the previous manifest, journal and raw/ frames first
};

// What opening in kResume found (all zero for the other modes).
struct ResumeReport {
  size_t kept = 0;          // frames on disk and listed again
  size_t adopted = 0;       // whole frames on disk whose journal line was never written (crash)
  size_t dropped = 0;       // listed or found frames with a missing or truncated file: removed
  size_t cut_lines = 0;     // journal lines cut by a crash or not JSON: ignored
  int stale_temps = 0;      // temporary files of dead processes removed
  nlohmann::json to_json() const;
};

class SequenceWriter {
 public:
  // `pair` is the rig pair's name (recorded in every sidecar); `rig_block` and
  // `provenance` go into the manifest as they are. kResume refuses
  // (usage Error) when the recorded manifest's rig differs from `rig_block`.
  // Throws a usage Error naming DIR/manifest.json when kNew finds a sequence, and
  // DiskFull when the reserve does not fit.
  SequenceWriter(std::string dir, std::string pair, nlohmann::json rig_block, nlohmann::json provenance, WriterOptions options,
                 WriterMode mode);
  // Without close(): the manifest is brought up to date (complete: false), best effort.
  ~SequenceWriter();
  SequenceWriter(const SequenceWriter&) = delete;
  SequenceWriter& operator=(const SequenceWriter&) = delete;

  // Thread-safe: "000000", "000001", ... (on resume: after the highest id on disk).
  std::string next_id();

  // Thread-safe; concurrent calls take different ids (from next_id()). Images:
  // CV_8UC1, CV_16UC1 or CV_8UC3 (RGB), written losslessly at their depth. On
  // return the frame is on disk and journaled. On any failure it throws (a runtime
  // Error naming the file; io::DiskFull saying "disk full" for ENOSPC), removes
  // what it wrote of the frame and journals nothing. After the first "disk full"
  // the reserve is released and every later write() throws DiskFull: the session
  // stops and close()s. A failing periodic manifest rewrite does not fail the
  // frame (it is journaled); it is retried later and by close().
  void write(const std::string& id, const FramePair& pair);

  // After every write() has returned: writes the final manifest with "complete":
  // true and `capture_summary`'s keys (stop_reason, counts, ...) in "capture",
  // then removes the reserve. Throws when the manifest cannot be written even with
  // the reserve released; the journal then remains the record.
  void close(const nlohmann::json& capture_summary);

  size_t frames() const;
  uint64_t bytes_written() const { return bytes_written_.load(); }  // PNGs + sidecars + journal
  const ResumeReport& resume_report() const { return resume_; }
  const std::string& dir() const { return dir_; }

 private:
  // Ids sort as numbers ("1000000" after "999999"): shorter first, then by text.
  struct IdLess {
    bool operator()(const std::string& a, const std::string& b) const {
      return a.size() != b.size() ? a.size() < b.size() : a < b;
    }
  };
  class BufferLease;

  void open_new(WriterMode mode);
  void open_resume();
  void open_journal();
  void make_reserve();
  void grow_reserve(uint64_t bytes, bool must);  // manifest_mu_ held (or still opening)
  void release_reserve();
  void append_journal(const std::string& id, const std::string& line);
  void rollback(const std::vector<std::string>& committed);
  void check_running(const std::string& id) const;
  // After a frame: rewrites the manifest when the interval has passed; a
  // failure is kept for later (a full disk stops the writer).
  void maybe_write_manifest();
  // manifest_mu_ held. `summary` null: a running sequence ("complete": false). Throws.
  void write_manifest_locked(const nlohmann::json* summary);
  void stop_on_disk_full();

  std::string dir_, pair_, manifest_path_, journal_path_, reserve_path_;
  nlohmann::json rig_, provenance_;
  WriterOptions options_;
  ResumeReport resume_;

  std::atomic<uint64_t> next_{0};
  std::atomic<uint64_t> bytes_written_{0};
  std::atomic<bool> disk_full_{false};
  std::atomic<bool> closed_{false};

  // Journal state: the frame entries (each a one-line JSON object) by id.
  mutable std::mutex journal_mu_;
  int journal_fd_ = -1;
  uint64_t journal_size_ = 0;
  std::map<std::string, std::string, IdLess> entries_;
  std::set<std::string> in_flight_;

  // Manifest state; taken before journal_mu_ when both are needed.
  std::mutex manifest_mu_;
  std::chrono::steady_clock::time_point last_manifest_{};
  std::string manifest_text_;  // reused between rewrites (large for long sequences)
  uint64_t reserve_size_ = 0;  // 0 = no reserve file

  // Encoded-PNG buffers, one per concurrent writer, reused across frames.
  std::mutex pool_mu_;
  std::vector<std::unique_ptr<std::vector<unsigned char>>> pool_;
};

// Per-frame sidecar of one image (what <id>.png.json holds).
nlohmann::json frame_sidecar(const RawFrame& frame, const std::string& role, const std::string& pair);
// The manifest/journal entry of frame `id` from its two sidecars; `t` is the left
// device timestamp in seconds (the manifest's "t_clock" says so).
nlohmann::json frame_entry(const std::string& id, const nlohmann::json& left_sidecar,
                           const nlohmann::json& right_sidecar);

}  // namespace noctua::capture
