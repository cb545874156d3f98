// The canonical form of a manifest and the run id.
//
// Canonical text, format v1 (every line ends in '\n'):
//   chute canonical manifest v1
//   <key> = <value>        every manifest key, after defaults and preset, sorted by key
//   [code]
//   <field> = <value>      the BuildInfo fields, sorted by name
// Floats are their IEEE-754 bits ("f64:0x3f0a36e2eb1c432d"), never decimal text, so no
// printing or parsing routine can blur two values into one; integers are decimal, strings
// TOML basic strings, booleans true/false. The text holds no preset name and no comments:
// two manifests that resolve to the same values are the same run.
//
// A forked run (provenance/run/fork.hpp) appends a [fork] part after [code]:
//   [fork]
//   parent_checkpoint = "<object address>"
//   parent_run = "<run id>"
//   parent_step = <step>
//   [fork.set]
//   <key> = <value>        each key whose value differs from the parent's, sorted by key
// The parameter lines still spell out the child's whole manifest; [fork.set] only records
// which of them the fork changed. Runs that are not forks have no [fork] part, so their
// text and id are those of format v1 before forks existed.
//
// The run id is the SHA-256 of these bytes, so `sha256sum` of a stored canonical file
// reproduces it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "provenance/manifest/build_info.hpp"
#include "provenance/manifest/keys.hpp"
#include "provenance/manifest/manifest.hpp"
#include "storage/run_status.hpp"

namespace chute::provenance {

// Where a forked run starts: a checkpoint of its parent, and the keys it changed.
struct ForkOrigin {
  std::string parent_run;                              // full run id
  std::uint64_t parent_step = 0;                       // step of the parent checkpoint
  std::string parent_checkpoint;                       // its object address
  std::vector<std::pair<std::string, Value>> changes;  // sorted by key, values of the child
  // A fork to a smaller run.dt counts its steps in the new dt: the parent's state at
  // parent_step becomes the child's state at start_step = flow_start + t_fork / dt_child,
  // so that flow time = (step - flow_start) * dt_child continues the parent's flow time
  // (fork.hpp). Unset for a fork that keeps dt: its steps are its parent's, and its
  // canonical text has no start_step line.
  std::optional<std::uint64_t> start_step;
  // The child's step at which it starts from the parent's checkpoint.
  std::uint64_t child_start_step() const { return start_step.value_or(parent_step); }
  // A member of a predictability ensemble: every mobile particle's velocity scaled by
  // 1 + eps xi as the fork starts, xi uniform in [-1, 1) from the counter-based RNG keyed
  // by (member, particle id) (fork.hpp). Unset for a plain fork, which has no such lines.
  struct Perturbation {
    double eps = 0.0;
    std::uint64_t member = 0;  // >= 1
    bool operator==(const Perturbation&) const = default;
  };
  std::optional<Perturbation> perturbation;
  bool operator==(const ForkOrigin&) const = default;
};

// The parameter lines alone (what a run computes, whatever built it).
std::string parameters_text(const Manifest& m);
// The [code] part: the header line and one line per BuildInfo field.
std::string code_text(const BuildInfo& code);
// The full canonical text.
std::string canonical_text(const Manifest& m, const BuildInfo& code);
// The full canonical text of a forked run (with its [fork] part).
std::string canonical_text(const Manifest& m, const BuildInfo& code, const ForkOrigin& fork);

// Lower-case hex SHA-256 of `canonical`.
std::string run_id(const std::string& canonical);
// run_id(canonical_text(m, code)).
std::string manifest_run_id(const Manifest& m, const BuildInfo& code = build_info());

struct CanonicalRecord {
  Manifest manifest;  // preset empty: the canonical form does not record it
  BuildInfo code;
  std::optional<ForkOrigin> fork;  // set for a forked run
};

// Reads a canonical text back, e.g. to reproduce a run from its record. Accepts only the
// exact canonical bytes (canonical_text of the result equals `text`) and a manifest that
// passes validate_manifest; throws ManifestError naming `source_name` and the line.
CanonicalRecord parse_canonical(const std::string& text, const std::string& source_name);

// The canonical record a run was created with, read back from its RunCreated event (errors
// name "run <id> (RunCreated)"), and its manifest: the one way to read a recorded run's
// parameters.
CanonicalRecord recorded_record(const storage::RunStatus& status);
Manifest recorded_manifest(const storage::RunStatus& status);

}  // namespace chute::provenance
