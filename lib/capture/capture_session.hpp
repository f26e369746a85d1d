#pragma once
// A recording: one acquisition thread per camera, timestamp pairing per rig
// pair, a bounded queue to the writer threads, an optional software-trigger
// thread, and the stop logic. Acquisition never waits for the disk: when the
// queue is full the new pair is dropped and counted.
//
// Stops on: the frame count reached by every pair, the duration, a stop request
// (SIGINT/SIGTERM set `stop_requested`), every replay source exhausted, a camera
// lost, or a write error (disk full). Whatever the reason, the queued pairs are
// written (unless the disk failed), every pair's manifest is closed, and the
// result says why it stopped.
#include <atomic>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "capture/camera_source.hpp"
#include "capture/capture_rig.hpp"
#include "capture/frame_pairing.hpp"
#include "capture/sequence_writer.hpp"
#include "core/option_binding.hpp"

namespace noctua::capture {

struct SessionOptions {
  double duration_s = 0;        // 0 = until stopped
  int frames = 0;               // pairs to record per rig pair; 0 = unlimited
  int queue_pairs = 64;         // pairs waiting for the disk before new ones are dropped
  int writers = 2;              // writer threads (PNG encoding); the tool sets it from --threads
  double frame_timeout_s = 5;   // a camera silent this long counts as lost (0 = never)
  double status_interval_s = 1; // status line period
  template <class V>
  void visit(V& v) {
    v("duration", duration_s, Meta("Stop after this many seconds (0: until stopped)").in("s").min(0).no_hash());
    v("frames", frames, Meta("Stop after this many pairs per rig pair (0: until stopped)").min(0).no_hash());
    v("queue", queue_pairs, Meta("Pairs queued for the disk; a full queue drops new pairs (counted)").range(1, 100000).no_hash());
    v("frame_timeout", frame_timeout_s, Meta("A camera that sends nothing this long is lost (0: wait forever, e.g. for a hardware trigger)").in("s").min(0).no_hash());
    v("status_interval", status_interval_s, Meta("Seconds between status lines on stderr").in("s").range(0.05, 3600).no_hash());
  }
};

struct SessionCamera {
  CameraConfig config;
  std::unique_ptr<CameraSource> source;
};

struct SessionPair {
  PairConfig config;
  std::unique_ptr<SequenceWriter> writer;
};

struct CameraStatus {
  std::string name;
  double fps = 0;  // delivered frames per second since the previous status
  SourceStats stats;
};

struct PairStatus {
  std::string name;
  uint64_t written = 0;
  PairingStats pairing;
};

struct SessionStatus {
  double elapsed_s = 0;
  std::vector<CameraStatus> cameras;
  std::vector<PairStatus> pairs;
  uint64_t queue_drops = 0;
  size_t queue_depth = 0, queue_capacity = 0;
  double disk_mb_per_s = 0;  // since the previous status
};

// "12.0 s | left 30.0 fps right 30.0 fps | main 358 written, 1 unpaired | drops 0 | queue 2/64 | disk 18.3 MB/s"
std::string format_status(const SessionStatus& s);

struct SessionResult {
  std::string stop_reason;  // "frames", "duration", "signal", "end of replay", "camera lost", "disk full", "write failed"
  std::string error;        // what failed (camera lost, write error); empty otherwise
  nlohmann::json summary;   // per camera, per pair, queue; also written into each manifest
};

// Runs until a stop condition; closes every writer. `on_status` is called every
// status_interval_s from the calling thread (and once at the end). `on_event`
// gets, from the calling thread and before run_session returns, one object per
// frame or pair the recording lost:
//   {"event": "unpaired", "pair", "side", "camera", "frame_id", "device_ns", "host_ns", "reason"}
//   {"event": "dropped", "pair", "reason", "left": {camera, frame_id, device_ns, host_ns}, "right": {...},
//    "id"? (the frame id it had been given), "error"?}
// with dropped reasons "queue full", "disk full", "write failed", "discarded after write error".
// Each one is also counted in the summary (pairing stats; queue.dropped_full,
// dropped_disk_full, dropped_write_failed, discarded_after_write_error).
SessionResult run_session(std::vector<SessionCamera>& cameras, std::vector<SessionPair>& pairs,
                          std::optional<double> software_trigger_hz, const SessionOptions& options,
                          const std::atomic<bool>& stop_requested,
                          const std::function<void(const SessionStatus&)>& on_status,
                          const std::function<void(const nlohmann::json&)>& on_event);

}  // namespace noctua::capture
