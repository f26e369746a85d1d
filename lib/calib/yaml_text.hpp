#pragma once
// Reading YAML text with cv::FileStorage (Noctua has no YAML library): OpenCV's
// parser needs its "%YAML:1.0" header and wants block sequences indented under
// their key, which the ROS and Kalibr writers do not do. Both are normalised here;
// the result is the same YAML document.
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/error.hpp"

namespace noctua::calib {

// Parses `text`; throws a usage Error "<source>: cannot parse YAML: <why>".
cv::FileStorage open_yaml(const std::string& text, const std::string& source);

// Runs a YAML importer's body. cv::FileNode throws cv::Exception on a node of the
// wrong kind (a scalar where a map is expected) and cv::FileStorage throws
// std::length_error on some malformed text: both become one usage Error naming
// `source`, so no library exception reaches a tool (found by tests/fuzz).
template <class F>
auto guard_yaml(const std::string& source, F&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const Error&) {
    throw;
  } catch (const cv::Exception& e) {
    throw_usage("", source, "", "", "unexpected YAML structure: " + e.err);
  } catch (const std::length_error& e) {
    throw_usage("", source, "", "", std::string("cannot parse YAML: ") + e.what());
  }
}

// Numbers of a scalar or sequence node; throws a usage Error naming source and key
// when the node is missing, not numeric, or has not `count` entries (count < 0: any).
std::vector<double> yaml_numbers(const cv::FileNode& node, const std::string& source, const std::string& key,
                                 int count = -1);

// `text` with "%YAML:1.0" prepended when missing and "- " items that sit at their
// parent key's indentation indented by two more spaces.
std::string normalise_yaml(const std::string& text);

// Formats a double with enough digits to round-trip.
std::string yaml_number(double v);

}  // namespace noctua::calib
