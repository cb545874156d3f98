// Shared fixtures of the end-to-end workflow tests (tests/test_workflows_*.cpp), which run
// the real `chute` binary (CHUTE_BINARY) on tests/manifests/wf_flow.toml (the tiny pile, well
// under a second each); the libraries only inspect what the binary wrote.
//
// Inline functions in a named namespace, not static ones: the parent run is built once per
// test process, shared by every file (a function-local static).
#pragma once

#include <catch2/catch.hpp>

#include <stdlib.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "core/sha256.hpp"
#include "storage/run_store.hpp"

#include "cli_runner.hpp"
#include "scoped_env.hpp"
#include "storage_fixtures.hpp"

namespace chute::test::workflows {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

inline constexpr std::chrono::milliseconds kDeadline = 300s;  // only a hung process reaches it

inline fs::path wf_manifest() {
  return fs::path(CHUTE_SOURCE_DIR) / "tests" / "manifests" / "wf_flow.toml";
}

inline CommandResult chute_cmd(std::vector<std::string> args,
                               std::chrono::milliseconds deadline = kDeadline) {
  args.insert(args.begin(), CHUTE_BINARY);
  return test::run_command(args, deadline);
}

inline CommandResult chute_ok(const std::vector<std::string>& args) {
  CommandResult r = chute_cmd(args);
  INFO("chute " << args.front() << ": " << r.describe());
  REQUIRE(r.exit_code == 0);
  return r;
}

// "<word> <64 hex>" lines of stdout, e.g. the "run <id> ..." and "digest <d>" lines.
inline std::string word_after(const CommandResult& r, const std::string& word) {
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) {
    std::istringstream l(line);
    std::string w, value;
    l >> w >> value;
    if (w == word && core::is_sha256_hex(value)) return value;
  }
  FAIL("no \"" << word << " <hex>\" line in: " << r.describe());
  return {};
}

// Runs the workflow manifest into a fresh store: the parent of the fork, replay and diff
// tests. One per process, so they share its second of CPU.
struct Parent {
  ScratchDir dir;
  fs::path store;
  std::string id;
  storage::RunStatus status;
};

inline const Parent& parent() {
  static std::unique_ptr<Parent> p;
  if (!p) {
    p = std::make_unique<Parent>();
    p->store = p->dir.path() / "store";
    const auto r = chute_ok({"run", wf_manifest().string(), "--store", p->store.string()});
    p->id = word_after(r, "run");
    p->status = storage::RunStore(p->store).status(p->id);
    REQUIRE(p->status.finished);
    REQUIRE(p->status.checkpoints.size() >= 4);
  }
  return *p;
}

inline void copy_store(const fs::path& from, const fs::path& to) {
  fs::copy(from, to, fs::copy_options::recursive);
}

// Sets an environment variable for the scope (TMPDIR for the scratch stores of reproduce).
using chute::test::ScopedEnv;

// The fork of the parent at its second checkpoint with less friction.
inline std::vector<std::string> fork_args(const Parent& p, const fs::path& store) {
  return {"fork",    p.id.substr(0, 12) + "@" + std::to_string(p.status.checkpoints[1].step),
          "--set",   "contact.friction=0.3",
          "--note",  "less friction",
          "--store", store.string()};
}

}  // namespace chute::test::workflows
