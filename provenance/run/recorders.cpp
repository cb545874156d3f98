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

const core::State& StepSample::state() const {
  if (state_) return *state_;
  if (!taken_) taken_ = sim_->state();
  return *taken_;
}

experiments::SumsSource StepSample::sums() const {
  return sim_ ? experiments::sums_of(*sim_) : experiments::sums_of(*state_);
}

void ProfileRecorder::record(std::uint64_t step, const StepSample& at) {
  const bool exact = summation_ == experiments::Summation::exact;
  if (profiles_.on(step)) {
    const double t = profiles_.time_at(step);
    sink_.append_profile(
        exact ? experiments::exact_profile_sample(at.sums(), at.box(), sink_.grid(), normalizer_,
                                                  step, t)
              : experiments::profile_sample(at.state(), sink_.grid(), normalizer_, step, t));
  }
  if (energy_.on(step)) {
    const double t = energy_.time_at(step);
    sink_.append_kinetic_energy(exact
                                    ? experiments::exact_kinetic_energy(at.sums(), step, t)
                                    : experiments::kinetic_energy(at.state().particles, step, t));
  }
}

void SnapshotRecorder::record(std::uint64_t step, const StepSample& at) {
  const core::State& state = at.state();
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

void DigestRecorder::record(std::uint64_t step, const StepSample& at) {
  report_(step, core::to_hex(core::state_digest(at.state())));
}

std::uint64_t Recorders::next_due(std::uint64_t now) const {
  std::uint64_t next = kNeverDue;
  for (const Recorder* r : list_) next = std::min(next, r->next_due(now));
  return next;
}

bool Recorders::due(std::uint64_t step) const {
  return std::any_of(list_.begin(), list_.end(), [&](const Recorder* r) { return r->due(step); });
}

void Recorders::record(std::uint64_t step, const StepSample& at) const {
  for (Recorder* r : list_)
    if (r->due(step)) r->record(step, at);
}

}  // namespace chute::provenance
