#include "eval/regression.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>

#include "core/error.hpp"
#include "eval/disparity_metrics.hpp"

namespace noctua::eval {

namespace {

const char* const kRegressionStage = "regression";

std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string signed_fmt(double v) { return (v >= 0 ? "+" : "") + fmt(v); }

const nlohmann::json& aggregate_of(const nlohmann::json& doc, const std::string& name) {
  if (!doc.is_object()) throw_runtime(kRegressionStage, name, "metrics document is not a JSON object");
  auto it = doc.find("aggregate");
  if (it == doc.end() || !it->is_object()) {
    throw_runtime(kRegressionStage, name, "metrics document has no \"aggregate\" object");
  }
  return *it;
}

// id -> metrics object, or empty with has_frames = false when "frames" is absent.
std::map<std::string, const nlohmann::json*> frames_of(const nlohmann::json& doc,
                                                       const std::string& name,
                                                       bool& has_frames) {
  std::map<std::string, const nlohmann::json*> out;
  auto it = doc.find("frames");
  has_frames = it != doc.end();
  if (!has_frames) return out;
  if (!it->is_array()) throw_runtime(kRegressionStage, name, "\"frames\" is not an array");
  for (size_t i = 0; i < it->size(); ++i) {
    const nlohmann::json& f = (*it)[i];
    const std::string where = "frames[" + std::to_string(i) + "]";
    if (!f.is_object() || !f.contains("id") || !f["id"].is_string()) {
      throw_runtime(kRegressionStage, name, where + " has no string \"id\"");
    }
    if (!f.contains("metrics") || !f["metrics"].is_object()) {
      throw_runtime(kRegressionStage, name, where + " has no \"metrics\" object");
    }
    if (!out.emplace(f["id"].get<std::string>(), &f["metrics"]).second) {
      throw_runtime(kRegressionStage, name, where + ": frame id \"" + f["id"].get<std::string>() +
                                      "\" appears twice");
    }
  }
  return out;
}

bool is_worse(const std::string& metric, double current, double baseline, double tol) {
  return lower_is_better(metric) ? current > baseline + tol : current < baseline - tol;
}

}  // namespace

std::vector<Tolerance> parse_tolerances(const std::vector<std::string>& specs) {
  std::vector<Tolerance> out;
  std::set<std::string> seen;
  for (const std::string& spec : specs) {
    const size_t eq = spec.find('=');
    if (eq == std::string::npos) {
      throw_usage(kRegressionStage, "", "tolerance", spec, "expected METRIC=VALUE, e.g. bad_2.0=0.1");
    }
    const std::string metric = spec.substr(0, eq);
    const std::string value = spec.substr(eq + 1);
    for (char c : spec) {
      if (std::isspace(static_cast<unsigned char>(c))) {
        throw_usage(kRegressionStage, "", "tolerance", spec, "whitespace is not allowed in METRIC=VALUE");
      }
    }
    if (metric.empty()) throw_usage(kRegressionStage, "", "tolerance", spec, "the metric name is empty");
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0') {
      throw_usage(kRegressionStage, "", "tolerance." + metric, value, "not a number");
    }
    if (!std::isfinite(v) || v < 0.0) {
      throw_usage(kRegressionStage, "", "tolerance." + metric, value,
                  "Violated constraint: finite and >= 0 (tolerances are one-sided)");
    }
    if (!seen.insert(metric).second) {
      throw_usage(kRegressionStage, "", "tolerance." + metric, value, "metric is given more than once");
    }
    out.push_back({metric, v});
  }
  return out;
}

RegressionResult check_regression(const nlohmann::json& current, const nlohmann::json& baseline,
                                  const std::vector<Tolerance>& tolerances,
                                  const std::string& baseline_name) {
  const std::string bname = "baseline '" + baseline_name + "'";
  const nlohmann::json& cur = aggregate_of(current, "current");
  const nlohmann::json& base = aggregate_of(baseline, baseline_name);
  RegressionResult r;

  std::vector<Tolerance> checks = tolerances;
  if (checks.empty()) {
    // nlohmann objects iterate in key order, which keeps the report stable.
    for (auto it = base.begin(); it != base.end(); ++it) {
      if (!cur.contains(it.key())) {
        r.lines.push_back("note: " + it.key() + " is in the " + bname +
                          " but not in the current run; not checked");
      } else if (is_count_metric(it.key())) {
        r.lines.push_back("note: " + it.key() + " is a count; not checked");
      } else {
        checks.push_back({it.key(), 0.0});
      }
    }
    for (auto it = cur.begin(); it != cur.end(); ++it) {
      if (!base.contains(it.key())) {
        r.lines.push_back("note: " + it.key() + " is in the current run but not in the " +
                          bname + "; not checked");
      }
    }
    if (checks.empty()) {
      r.failures.push_back("no aggregate metric in common between the current run and the " +
                           bname);
    }
  }

  std::vector<Tolerance> comparable;
  for (const Tolerance& t : checks) {
    const auto b = base.find(t.metric);
    const auto c = cur.find(t.metric);
    std::string problem;
    if (b == base.end()) {
      problem = "missing from the " + bname;
    } else if (c == cur.end()) {
      problem = "missing from the current run";
    } else if (!b->is_number()) {
      problem = "not a number in the " + bname + " (" + b->dump() + ")";
    } else if (!c->is_number()) {
      problem = "not a number in the current run (" + c->dump() + ")";
    }
    if (!problem.empty()) {
      r.failures.push_back(t.metric + ": " + problem);
      r.lines.push_back(t.metric + ": " + problem + " FAIL");
      continue;
    }
    const double bv = b->get<double>();
    const double cv = c->get<double>();
    const bool worse = is_worse(t.metric, cv, bv, t.value);
    const std::string line = t.metric + ": current " + fmt(cv) + ", baseline " + fmt(bv) +
                             " (" + signed_fmt(cv - bv) + ", tolerance " + fmt(t.value) + ", " +
                             (lower_is_better(t.metric) ? "lower" : "higher") + " is better) " +
                             (worse ? "WORSE" : "ok");
    r.lines.push_back(line);
    if (worse) r.failures.push_back(line);
    comparable.push_back(t);
  }

  bool cur_has = false, base_has = false;
  const auto cur_frames = frames_of(current, "current", cur_has);
  const auto base_frames = frames_of(baseline, baseline_name, base_has);
  if (!cur_has || !base_has) {
    r.lines.push_back("note: frames not compared (\"frames\" missing from " +
                      std::string(cur_has ? "the " + bname : "the current run") + ")");
  } else {
    for (const auto& [id, m] : base_frames) {
      if (!cur_frames.count(id)) {
        r.failures.push_back("frame " + id + ": in the " + bname + " but not in the current run");
      }
    }
    for (const auto& [id, m] : cur_frames) {
      if (!base_frames.count(id)) {
        r.failures.push_back("frame " + id + ": in the current run but not in the " + bname);
      }
    }
    for (const Tolerance& t : comparable) {
      for (const auto& [id, bm] : base_frames) {
        const auto ci = cur_frames.find(id);
        if (ci == cur_frames.end()) continue;
        const auto b = bm->find(t.metric);
        const auto c = ci->second->find(t.metric);
        if (b == bm->end() || c == ci->second->end() || !b->is_number() || !c->is_number()) {
          continue;
        }
        const double bv = b->get<double>(), cv = c->get<double>();
        if (is_worse(t.metric, cv, bv, t.value)) {
          r.lines.push_back("  frame " + id + ": " + t.metric + " " + fmt(cv) + " vs " +
                            fmt(bv) + " (" + signed_fmt(cv - bv) + ")");
        }
      }
    }
  }

  r.passed = r.failures.empty();
  return r;
}

}  // namespace noctua::eval
