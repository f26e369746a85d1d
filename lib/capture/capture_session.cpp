#include "capture/capture_session.hpp"

#include <chrono>
#include <cstdio>
#include <mutex>
#include <thread>

#include "capture/bounded_queue.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace noctua::capture {
namespace {
using Clock = std::chrono::steady_clock;
using nlohmann::json;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

json frame_ref(const RawFrame& f) {
  return {{"camera", f.camera}, {"frame_id", f.frame_id}, {"device_ns", f.device_ns}, {"host_ns", f.host_ns}};
}

struct QueuedPair {
  size_t pair;
  std::string id;
  FramePair frames;
};

// One recording. Routing (pairing + enqueueing) runs under one mutex: it is
// cheap next to a frame period, and it makes "is there room, take an id,
// enqueue" atomic, so a dropped pair never consumes a frame id.
class Session {
 public:
  Session(std::vector<SessionCamera>& cameras, std::vector<SessionPair>& pairs, const SessionOptions& o)
      : cameras_(cameras), pairs_(pairs), options_(o), queue_(o.queue_pairs) {
    for (const auto& p : pairs) {
      pairers_.emplace_back(p.config.tolerance_ms, p.config.clock == "host");
      accepted_.push_back(0);
      written_.push_back(std::make_unique<std::atomic<uint64_t>>(0));
    }
  }

  SessionResult run(std::optional<double> software_trigger_hz, const std::atomic<bool>& stop_requested,
                    const std::function<void(const SessionStatus&)>& on_status,
                    const std::function<void(const json&)>& on_event);

 private:
  void acquire(size_t cam) {
    CameraSource& src = *cameras_[cam].source;
    const std::string& name = cameras_[cam].config.name;
    auto last_frame = Clock::now();
    while (!stopping_) {
      std::optional<RawFrame> f;
      try {
        f = src.next(std::chrono::milliseconds(100));
      } catch (const DeviceLost& e) {
        return fail("camera lost", "camera \"" + name + "\" lost: " + e.what());
      } catch (const std::exception& e) {
        return fail("camera failed", "camera \"" + name + "\": " + e.what());
      }
      if (!f) {
        if (src.exhausted()) break;
        if (options_.frame_timeout_s > 0 && seconds_since(last_frame) > options_.frame_timeout_s)
          return fail("camera lost", "camera \"" + name + "\" sent no frame for " +
                                         std::to_string(options_.frame_timeout_s) + " s");
        continue;
      }
      last_frame = Clock::now();
      route(cam, std::move(*f));
    }
    exhausted_++;
  }

  void write_loop() {
    while (auto item = queue_.pop()) {
      try {
        pairs_[item->pair].writer->write(item->id, item->frames);
        (*written_[item->pair])++;
      } catch (const io::DiskFull& e) {
        dropped_disk_full_++;
        log_dropped(item->pair, "disk full", item->frames.left, item->frames.right, item->id, e.what());
        fail("disk full", e.what());
        discard_queued();  // the disk is gone: queued pairs cannot be kept
      } catch (const std::exception& e) {
        dropped_write_failed_++;
        log_dropped(item->pair, "write failed", item->frames.left, item->frames.right, item->id, e.what());
        fail("write failed", e.what());
        discard_queued();
      }
    }
  }

  void discard_queued() {
    for (const QueuedPair& q : queue_.discard()) {
      discarded_++;
      log_dropped(q.pair, "discarded after write error", q.frames.left, q.frames.right, q.id, "");
    }
  }

  // Events are queued here and written by the calling thread (drain_events), so
  // that neither acquisition nor the writers wait for the log file.
  void log_event(json e) {
    std::lock_guard<std::mutex> lock(events_mutex_);
    events_.push_back(std::move(e));
  }
  void log_dropped(size_t p, const std::string& reason, const RawFrame& left, const RawFrame& right,
                   const std::string& id, const std::string& error) {
    json e = {{"event", "dropped"}, {"pair", pairs_[p].config.name}, {"reason", reason},
              {"left", frame_ref(left)}, {"right", frame_ref(right)}};
    if (!id.empty()) e["id"] = id;
    if (!error.empty()) e["error"] = error;
    log_event(std::move(e));
  }
  // Called with route_mutex_ held, after every push to or flush of pair p's pairer.
  void log_unpaired(size_t p) {
    for (const UnpairedFrame& u : pairers_[p].take_unpaired())
      log_event({{"event", "unpaired"},
                 {"pair", pairs_[p].config.name},
                 {"side", u.side == Side::kLeft ? "left" : "right"},
                 {"camera", u.camera},
                 {"frame_id", u.frame_id},
                 {"device_ns", u.device_ns},
                 {"host_ns", u.host_ns},
                 {"reason", u.overflow ? "other camera silent (pending frames full)" : "no partner within tolerance"}});
  }
  void drain_events(const std::function<void(const json&)>& on_event) {
    std::vector<json> events;
    {
      std::lock_guard<std::mutex> lock(events_mutex_);
      events.swap(events_);
    }
    for (const json& e : events) on_event(e);
  }

  void trigger_loop(double hz, const std::vector<size_t>& cams) {
    auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / hz));
    auto next = Clock::now();
    while (!stopping_) {
      // Back to back, so the cameras expose as close together as software allows.
      for (size_t c : cams) cameras_[c].source->software_trigger();
      next += period;
      std::this_thread::sleep_until(next);
    }
  }

  void route(size_t cam, RawFrame frame) {
    std::lock_guard<std::mutex> lock(route_mutex_);
    const std::string& name = cameras_[cam].config.name;
    for (size_t p = 0; p < pairs_.size(); ++p) {
      const PairConfig& pc = pairs_[p].config;
      if (pc.left != name && pc.right != name) continue;
      Side side = pc.left == name ? Side::kLeft : Side::kRight;
      // cv::Mat copies share pixels: a camera in two pairs costs no image copy.
      for (auto& fp : pairers_[p].push(side, frame)) enqueue(p, std::move(fp.first), std::move(fp.second));
      log_unpaired(p);
    }
  }

  // Pairs still held by the pairers once acquisition has ended.
  void flush_pairers() {
    std::lock_guard<std::mutex> lock(route_mutex_);
    for (size_t p = 0; p < pairs_.size(); ++p) {
      for (auto& fp : pairers_[p].flush()) enqueue(p, std::move(fp.first), std::move(fp.second));
      log_unpaired(p);
    }
  }

  // Called with route_mutex_ held.
  void enqueue(size_t p, RawFrame left, RawFrame right) {
    if (options_.frames > 0 && accepted_[p] >= static_cast<uint64_t>(options_.frames)) return;
    if (queue_.size() >= queue_.capacity()) {
      queue_drops_++;
      log_dropped(p, "queue full", left, right, "", "");
      return;
    }
    QueuedPair q{p, pairs_[p].writer->next_id(), FramePair{std::move(left), std::move(right)}};
    const RawFrame l = q.frames.left, r = q.frames.right;  // shares the pixels, no copy
    if (queue_.try_push(std::move(q))) {
      accepted_[p]++;
    } else {  // closed after a write error
      discarded_++;
      log_dropped(p, "discarded after write error", l, r, "", "");
    }
  }

  bool all_pairs_done() {
    if (options_.frames <= 0) return false;
    std::lock_guard<std::mutex> lock(route_mutex_);
    for (uint64_t a : accepted_)
      if (a < static_cast<uint64_t>(options_.frames)) return false;
    return true;
  }

  // Rates are over `dt` seconds since the previous status (last_* updated).
  SessionStatus status(double elapsed, double dt) {
    SessionStatus s;
    s.elapsed_s = elapsed;
    for (size_t c = 0; c < cameras_.size(); ++c) {
      CameraStatus cs{cameras_[c].config.name, 0, cameras_[c].source->stats()};
      cs.fps = dt > 0 ? (cs.stats.delivered - last_delivered_[c]) / dt : 0;
      last_delivered_[c] = cs.stats.delivered;
      s.cameras.push_back(cs);
    }
    {
      std::lock_guard<std::mutex> lock(route_mutex_);
      for (size_t p = 0; p < pairs_.size(); ++p)
        s.pairs.push_back({pairs_[p].config.name, written_[p]->load(), pairers_[p].stats()});
      s.queue_drops = queue_drops_;
    }
    uint64_t bytes = 0;
    for (const auto& p : pairs_) bytes += p.writer->bytes_written();
    s.disk_mb_per_s = dt > 0 ? (bytes - last_bytes_) / dt / 1e6 : 0;
    last_bytes_ = bytes;
    s.queue_depth = queue_.size();
    s.queue_capacity = queue_.capacity();
    return s;
  }

  json summary(const SessionResult& r, const SessionStatus& last, double seconds) const {
    json cams = json::object(), prs = json::object();
    for (size_t c = 0; c < cameras_.size(); ++c)
      cams[cameras_[c].config.name] = {{"source", cameras_[c].source->describe()},
                                       {"settings", cameras_[c].source->applied_settings()},
                                       {"stats", last.cameras[c].stats.to_json()}};
    for (const auto& p : last.pairs) prs[p.name] = {{"written", p.written}, {"pairing", p.pairing.to_json()}};
    return {{"stop_reason", r.stop_reason},
            {"error", r.error},
            {"seconds", seconds},
            {"cameras", cams},
            {"pairs", prs},
            {"queue", {{"capacity", options_.queue_pairs},
                       {"high_water", queue_.high_water()},
                       {"dropped_full", last.queue_drops},
                       {"dropped_disk_full", dropped_disk_full_.load()},
                       {"dropped_write_failed", dropped_write_failed_.load()},
                       {"discarded_after_write_error", discarded_.load()}}}};
  }

  // The first failure decides the stop reason.
  void fail(const std::string& reason, const std::string& error) {
    std::lock_guard<std::mutex> lock(fail_mutex_);
    if (error_.empty()) {
      reason_ = reason;
      error_ = error;
    }
    stopping_ = true;
  }

  std::vector<SessionCamera>& cameras_;
  std::vector<SessionPair>& pairs_;
  const SessionOptions& options_;
  BoundedQueue<QueuedPair> queue_;
  std::atomic<bool> stopping_{false};
  std::atomic<size_t> exhausted_{0};     // sources that ended (replays)
  std::atomic<uint64_t> discarded_{0};   // queued pairs thrown away after a write error
  std::atomic<uint64_t> dropped_disk_full_{0}, dropped_write_failed_{0};  // pairs whose own write failed
  std::mutex events_mutex_;
  std::vector<json> events_;  // for on_event, oldest first
  std::mutex fail_mutex_;
  std::string reason_, error_;
  std::mutex route_mutex_;  // guards the pairers, accepted_ and queue_drops_
  std::vector<FramePairer> pairers_;
  std::vector<uint64_t> accepted_;
  uint64_t queue_drops_ = 0;
  std::vector<std::unique_ptr<std::atomic<uint64_t>>> written_;
  std::vector<uint64_t> last_delivered_ = std::vector<uint64_t>(cameras_.size(), 0);
  uint64_t last_bytes_ = 0;
};

SessionResult Session::run(std::optional<double> software_trigger_hz, const std::atomic<bool>& stop_requested,
                           const std::function<void(const SessionStatus&)>& on_status,
                           const std::function<void(const json&)>& on_event) {
  const auto t0 = Clock::now();
  std::vector<std::thread> writers, acquirers;
  for (int i = 0; i < options_.writers; ++i) writers.emplace_back([&] { write_loop(); });
  std::string reason;
  try {
    for (auto& c : cameras_) c.source->start();
  } catch (const std::exception& e) {
    fail("camera failed", e.what());
  }
  if (!stopping_) {
    for (size_t c = 0; c < cameras_.size(); ++c) acquirers.emplace_back([&, c] { acquire(c); });
  }
  std::thread trigger;
  std::vector<size_t> triggered;
  for (size_t c = 0; c < cameras_.size(); ++c)
    if (cameras_[c].config.trigger == "software") triggered.push_back(c);
  if (!stopping_ && !triggered.empty()) trigger = std::thread([&] { trigger_loop(*software_trigger_hz, triggered); });

  auto last_status = t0;
  while (!stopping_) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    drain_events(on_event);
    double elapsed = seconds_since(t0);
    if (stop_requested) reason = "signal";
    else if (options_.duration_s > 0 && elapsed >= options_.duration_s) reason = "duration";
    else if (all_pairs_done()) reason = "frames";
    else if (exhausted_ == cameras_.size()) reason = "end of replay";
    if (!reason.empty()) break;
    double dt = seconds_since(last_status);
    if (dt >= options_.status_interval_s) {
      on_status(status(elapsed, dt));
      last_status = Clock::now();
    }
  }
  stopping_ = true;
  for (auto& t : acquirers) t.join();
  if (trigger.joinable()) trigger.join();
  for (auto& c : cameras_) {
    try {
      c.source->stop();
    } catch (const std::exception& e) {
      fail("camera failed", e.what());
    }
  }
  flush_pairers();
  queue_.close();
  for (auto& t : writers) t.join();
  drain_events(on_event);
  double dt = seconds_since(last_status);
  SessionStatus final_status = status(seconds_since(t0), dt);
  on_status(final_status);

  SessionResult result;
  result.stop_reason = error_.empty() ? reason : reason_;
  result.error = error_;
  result.summary = summary(result, final_status, seconds_since(t0));
  for (auto& p : pairs_) {
    try {
      p.writer->close(result.summary);
    } catch (const std::exception& e) {
      if (result.error.empty()) {
        result.stop_reason = "write failed";
        result.error = e.what();
        result.summary["stop_reason"] = result.stop_reason;
        result.summary["error"] = result.error;
      }
    }
  }
  return result;
}

}  // namespace

std::string format_status(const SessionStatus& s) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%.1f s |", s.elapsed_s);
  std::string line = buf;
  for (const auto& c : s.cameras) {
    std::snprintf(buf, sizeof buf, " %s %.1f fps", c.name.c_str(), c.fps);
    line += buf;
    if (c.stats.incomplete + c.stats.missed > 0) {
      std::snprintf(buf, sizeof buf, " (%llu broken, %llu missed)", (unsigned long long)c.stats.incomplete,
                    (unsigned long long)c.stats.missed);
      line += buf;
    }
  }
  line += " |";
  for (const auto& p : s.pairs) {
    std::snprintf(buf, sizeof buf, " %s %llu written, %llu unpaired", p.name.c_str(), (unsigned long long)p.written,
                  (unsigned long long)(p.pairing.unpaired_left + p.pairing.unpaired_right + p.pairing.overflow));
    line += buf;
  }
  std::snprintf(buf, sizeof buf, " | drops %llu | queue %zu/%zu | disk %.1f MB/s", (unsigned long long)s.queue_drops,
                s.queue_depth, s.queue_capacity, s.disk_mb_per_s);
  return line + buf;
}

SessionResult run_session(std::vector<SessionCamera>& cameras, std::vector<SessionPair>& pairs,
                          std::optional<double> software_trigger_hz, const SessionOptions& options,
                          const std::atomic<bool>& stop_requested,
                          const std::function<void(const SessionStatus&)>& on_status,
                          const std::function<void(const nlohmann::json&)>& on_event) {
  return Session(cameras, pairs, options).run(software_trigger_hz, stop_requested, on_status, on_event);
}

}  // namespace noctua::capture
