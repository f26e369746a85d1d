#pragma once
// Helpers shared by the io tests.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "core/error.hpp"

namespace noctua::test {

// Runs fn, expects a noctua::Error of `code`, returns its message ("" if none).
template <class F>
std::string error_message(F&& fn, ExitCode code) {
  try {
    fn();
  } catch (const Error& e) {
    EXPECT_EQ(static_cast<int>(e.code()), static_cast<int>(code)) << e.what();
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a noctua::Error: " << e.what();
    return "";
  }
  ADD_FAILURE() << "no noctua::Error thrown";
  return "";
}

inline void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline bool has_temp_files(const std::filesystem::path& dir) {
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".noctua-tmp-") != std::string::npos) return true;
  return false;
}

inline ::testing::AssertionResult contains(const std::string& haystack, const std::string& needle) {
  if (haystack.find(needle) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\"" << needle << "\" not in \"" << haystack << "\"";
}

// Evaluates each argument once.
#define EXPECT_CONTAINS(haystack, needle) EXPECT_TRUE(::noctua::test::contains((haystack), (needle)))

}  // namespace noctua::test
