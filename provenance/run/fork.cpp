#include "provenance/run/fork.hpp"

#include <bit>
#include <charconv>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "core/rng.hpp"
#include "provenance/manifest/keys.hpp"
#include "provenance/run/run_reference.hpp"
#include "provenance/run/run_schedule.hpp"
#include "storage/flow_start.hpp"
#include "storage/profiles_integrity.hpp"

namespace chute::provenance {
namespace {

// Why a key may not change at a fork (the key table's rule); empty if it may.
std::string fixed_reason(const std::string& key) {
  const KeyInfo* info = find_key(key);
  return info ? fork_refusal(info->fork) : std::string();
}

bool same_value(const Value& a, const Value& b) {
  // Floats compare by bits, as the canonical form (and so the run id) does.
  if (std::holds_alternative<double>(a) && std::holds_alternative<double>(b))
    return std::bit_cast<std::uint64_t>(std::get<double>(a)) ==
           std::bit_cast<std::uint64_t>(std::get<double>(b));
  return a == b;
}

bool same_grid(const experiments::ProfileGrid& a, const experiments::ProfileGrid& b) {
  return a.z_min == b.z_min && a.z_max == b.z_max && a.bin_width == b.bin_width &&
         a.variance_bin_width == b.variance_bin_width && a.include_frozen == b.include_frozen;
}

}  // namespace

void apply_fork_start(const ForkOrigin& origin, const std::string& address, core::State& state) {
  if (!origin.perturbation || address != origin.parent_checkpoint) return;
  const auto& p = *origin.perturbation;
  auto& particles = state.particles;
  for (std::size_t k = 0; k < particles.size(); ++k) {
    if (particles.frozen[k]) continue;
    const double xi =
        core::uniform(-1.0, 1.0, p.member, particles.id[k], core::Purpose::perturbation);
    particles.velocity[k] *= 1.0 + p.eps * xi;
  }
}

std::vector<storage::CheckpointRef> own_checkpoints(const storage::RunStatus& status,
                                                    const std::optional<ForkOrigin>& fork) {
  const std::uint64_t from = fork ? fork->child_start_step() : 0;
  std::vector<storage::CheckpointRef> own;
  for (const auto& c : status.checkpoints)
    if (c.step >= from) own.push_back(c);
  return own;
}

std::optional<std::uint64_t> renumbered_start(double parent_dt, double child_dt,
                                              std::uint64_t flow_start, std::uint64_t step) {
  const auto refuse = [&](const std::string& why) {
    throw ManifestError("--set run.dt: run.dt cannot change to " + format_float(child_dt) +
                        " at this fork (parent " + format_float(parent_dt) + "): " + why);
  };
  if (!(child_dt < parent_dt))
    refuse("a fork may only make dt smaller; the child's steps are counted in its own dt from "
           "the parent's flow start, and a larger dt would number them below the parent's");
  const double t_fork = static_cast<double>(step - flow_start) * parent_dt;
  const double steps = t_fork / child_dt;
  const double whole = std::round(steps);
  if (std::abs(steps - whole) > 1e-6 * std::max(1.0, whole))
    refuse("the fork's flow time " + format_float(t_fork) + " is not a whole number of steps "
           "of the new dt (" + format_float(steps) + "); choose a dt that divides it, e.g. " +
           format_float(parent_dt) + " / an integer");
  if (step == flow_start) return std::nullopt;  // t = 0: the same step in either clock
  return flow_start + static_cast<std::uint64_t>(whole);
}

ForkPlan plan_fork(const storage::RunStore& store, const ForkRequest& request,
                   const BuildInfo& code) {
  const storage::RunStatus parent = store.status(request.parent_run);
  const CanonicalRecord parent_record = recorded_record(parent);

  const storage::CheckpointRef start = checkpoint_at_step(parent, request.parent_step);
  if (!store.objects().contains(start.address))
    throw std::runtime_error("checkpoint " + start.address + " of run " + parent.run_id +
                             " at step " + std::to_string(start.step) +
                             " is not in the store (an imported run carries only the "
                             "checkpoints it was exported with)");

  // Fixed keys are refused by name before the whole-manifest checks, whose complaint (a box
  // too small for a new alpha, say) would miss the point.
  for (const auto& a : request.assignments) {
    const std::string key = a.substr(0, a.find('='));
    const auto b = key.find_first_not_of(" \t"), e = key.find_last_not_of(" \t");
    const std::string trimmed = b == std::string::npos ? "" : key.substr(b, e - b + 1);
    if (!find_key(trimmed)) continue;  // with_overrides names unknown keys
    if (const std::string why = fixed_reason(trimmed); !why.empty())
      throw ManifestError("--set " + a + ": " + trimmed + " cannot change at a fork: " + why);
  }
  ForkPlan plan;
  plan.manifest = with_overrides(parent_record.manifest, request.assignments);
  plan.origin.parent_run = parent.run_id;
  plan.origin.parent_step = start.step;
  plan.origin.parent_checkpoint = start.address;
  for (const auto& k : manifest_keys()) {
    const Value before = get_value(parent_record.manifest, k.key);
    const Value after = get_value(plan.manifest, k.key);
    if (same_value(before, after)) continue;
    const std::string key(k.key);
    if (const std::string why = fixed_reason(key); !why.empty())
      throw ManifestError("--set " + key + ": " + key + " cannot change at a fork (parent " +
                          toml_literal(before) + ", requested " + toml_literal(after) +
                          "): " + why);
    plan.origin.changes.emplace_back(key, after);
  }

  // The child inherits the parent's flow start, and its schedule with it.
  const std::optional<std::uint64_t> flow_start = storage::recorded_flow_start(store, parent);
  if (!flow_start)
    throw std::runtime_error("run " + parent.run_id + " does not say where its flow started " +
                             "(a fork whose parent is not in this store)");
  if (plan.manifest.run.dt != parent_record.manifest.run.dt)
    plan.origin.start_step = renumbered_start(parent_record.manifest.run.dt,
                                              plan.manifest.run.dt, *flow_start, start.step);
  const std::uint64_t child_start = plan.origin.child_start_step();
  const RunSchedule schedule(plan.manifest, *flow_start);
  if (schedule.end_step <= child_start)
    throw ManifestError(
        "--set run.duration: the fork would end at flow time " +
        format_float(schedule.flow_time(schedule.end_step, plan.manifest.run.dt)) +
        " (run.duration counts from the flow start), not after the fork's flow time " +
        format_float(schedule.flow_time(child_start, plan.manifest.run.dt)) +
        "; set a longer run.duration");

  if (request.perturbation) {
    const auto& p = *request.perturbation;
    if (!(p.eps > 0.0 && p.eps < 1.0))
      throw ManifestError("--perturb " + format_float(p.eps) +
                          ": expected a relative size in (0, 1), e.g. 1e-6");
    if (p.member == 0)
      throw ManifestError("--member 0: member 0 is the unperturbed fork (no --perturb)");
    plan.origin.perturbation = p;
  }
  plan.canonical = canonical_text(plan.manifest, code, plan.origin);
  plan.run_id = run_id(plan.canonical);
  return plan;
}

RunResult fork_run(storage::RunStore& store, const ForkRequest& request,
                   const DriverOptions& options) {
  const ForkPlan plan = plan_fork(store, request);
  if (store.has_run(plan.run_id)) {
    if (options.notice) options.notice("fork " + plan.run_id + " exists already; continuing it");
    return resume_run(store, plan.run_id, options);
  }
  return start_recorded_run(store, plan.canonical, options, request.note);
}

storage::Forked forked_event(const ForkOrigin& origin, const std::string& note) {
  storage::Forked e;
  e.parent_run_id = origin.parent_run;
  e.parent_step = origin.parent_step;
  e.parent_checkpoint = origin.parent_checkpoint;
  for (const auto& [key, value] : origin.changes)
    e.overrides += key + " = " + toml_literal(value) + "\n";
  if (origin.perturbation)
    e.overrides += "# velocities x (1 + " + format_float(origin.perturbation->eps) +
                   " xi), member " + std::to_string(origin.perturbation->member) + "\n";
  e.note = note;
  return e;
}

void verify_fork_start(const storage::RunStore& store, const ForkOrigin& origin,
                       const std::string& digest) {
  if (!store.has_run(origin.parent_run)) return;  // e.g. an imported fork: the address vouches
  const auto recorded = store.status(origin.parent_run).digest_at(origin.parent_step);
  if (recorded && *recorded != digest)
    throw std::runtime_error("checkpoint " + origin.parent_checkpoint + " has digest " + digest +
                             " but run " + origin.parent_run + " recorded " + *recorded +
                             " at step " + std::to_string(origin.parent_step));
}

void seed_fork_profiles(const storage::RunStore& store, const ForkOrigin& origin,
                        const std::filesystem::path& child_profiles,
                        const storage::ProfilesMeta& child_meta) {
  storage::ProfilesData data;
  data.meta = child_meta;
  if (store.has_run(origin.parent_run)) {
    const auto parent_path = store.profiles_path(origin.parent_run);
    std::error_code ec;
    if (std::filesystem::is_regular_file(parent_path, ec)) {
      storage::verify_run_profiles(parent_path, store.status(origin.parent_run));
      storage::ProfilesData parent = storage::read_profiles(parent_path);
      // Samples on another grid cannot share the child's datasets: the child then starts
      // its own series at the fork step.
      if (same_grid(parent.meta.grid, child_meta.grid)) {
        for (auto& p : parent.profiles)
          if (p.step <= origin.parent_step) data.profiles.push_back(std::move(p));
        for (const auto& e : parent.kinetic_energy)
          if (e.step <= origin.parent_step) data.kinetic_energy.push_back(e);
      }
    }
  }
  storage::write_profiles(child_profiles, data);
}

}  // namespace chute::provenance
