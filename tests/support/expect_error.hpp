#pragma once
// Assertions on noctua::Error shared by the unit tests.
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

inline ::testing::AssertionResult contains(const std::string& haystack, const std::string& needle) {
  if (haystack.find(needle) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\"" << needle << "\" not in \"" << haystack << "\"";
}

// Evaluates each argument once.
#define EXPECT_CONTAINS(haystack, needle) EXPECT_TRUE(::noctua::test::contains((haystack), (needle)))

}  // namespace noctua::test
