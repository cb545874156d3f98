#include "provenance/run/recorders.hpp"

#include <algorithm>

#include "core/digest.hpp"
#include "experiments/observables_energy.hpp"

namespace chute::provenance {

std::uint64_t ProfileRecorder::next_due(std::uint64_t now) const {
  return std::min(profiles_.next_after(now), energy_.next_after(now));
}

bool ProfileRecorder::due(std::uint64_t step) const {
  return profiles_.on(step) || energy_.on(step);
}

void ProfileRecorder::record(std::uint64_t step, const core::State& state) {
  if (profiles_.on(step))
    sink_.append_profile(experiments::profile_sample(state, sink_.grid(), normalizer_, step,
                                                     profiles_.time_at(step)));
  if (energy_.on(step))
    sink_.append_kinetic_energy(
        experiments::kinetic_energy(state.particles, step, energy_.time_at(step)));
}

void SnapshotRecorder::record(std::uint64_t step, const core::State& state) {
  if (written_ == 0) std::filesystem::create_directories(directory_);
  storage::write_snapshot(directory_ / storage::snapshot_file_name(step, options_), state.particles,
                          state.box, step, series_.time_at(step), options_);
  ++written_;
}

DigestRecorder::DigestRecorder(std::vector<std::uint64_t> steps, Report report,
                               std::function<bool(std::uint64_t)> skip)
    : steps_(std::move(steps)), report_(std::move(report)), skip_(std::move(skip)) {
  std::sort(steps_.begin(), steps_.end());
  steps_.erase(std::unique(steps_.begin(), steps_.end()), steps_.end());
}

std::uint64_t DigestRecorder::next_due(std::uint64_t now) const {
  auto it = std::upper_bound(steps_.begin(), steps_.end(), now);
  return it == steps_.end() ? kNeverDue : *it;
}

bool DigestRecorder::due(std::uint64_t step) const {
  return std::binary_search(steps_.begin(), steps_.end(), step) && !(skip_ && skip_(step));
}

void DigestRecorder::record(std::uint64_t step, const core::State& state) {
  report_(step, core::to_hex(core::state_digest(state)));
}

std::uint64_t Recorders::next_due(std::uint64_t now) const {
  std::uint64_t next = kNeverDue;
  for (const Recorder* r : list_) next = std::min(next, r->next_due(now));
  return next;
}

bool Recorders::due(std::uint64_t step) const {
  return std::any_of(list_.begin(), list_.end(), [&](const Recorder* r) { return r->due(step); });
}

void Recorders::record(std::uint64_t step, const core::Simulation& sim) const {
  if (!due(step)) return;
  record(step, sim.state());
}

void Recorders::record(std::uint64_t step, const core::State& state) const {
  for (Recorder* r : list_)
    if (r->due(step)) r->record(step, state);
}

}  // namespace chute::provenance
