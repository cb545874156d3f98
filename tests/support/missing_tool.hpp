// One policy for the tests that need a tool outside the build (lmp, h5py, xarray, Slurm,
// Chromium): where the tool is missing the test says so and stops, except under CI=true
// (what .ci/test sets), where a missing tool is a failure. CI never counts a test that did
// not run as passed.
#pragma once

#include <catch2/catch.hpp>

#include <cstdlib>
#include <string>

namespace chute::test {

inline bool missing_tool_fails() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true";
}

}  // namespace chute::test

// In a TEST_CASE: FAIL under CI=true, else a visible "SKIPPED" warning and return.
#define CHUTE_MISSING_TOOL(message)                                          \
  do {                                                                       \
    if (chute::test::missing_tool_fails()) FAIL(message << " (CI=true)");    \
    WARN("SKIPPED: " << message);                                            \
    return;                                                                  \
  } while (false)
