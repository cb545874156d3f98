// The end-of-run products from the stored samples: the time-averaged profile, its rolling
// mean of phi_c, H, the Bagnold fit, the bursts and whether the window was steady.
//
// Compute them from what the HDF5 file holds (storage::read_profiles) rather than from
// in-memory accumulators: a resumed run's file holds exactly the samples of an
// uninterrupted run, so its summary is then the same to the bit.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "experiments/bagnold.hpp"
#include "experiments/bursts.hpp"
#include "experiments/observables.hpp"
#include "experiments/observables_steady.hpp"

namespace chute::experiments {

struct SummaryOptions {
  double average_window = 2000.0;  // final time span averaged (the paper: 2000 tau)
  double dt = 5.0e-5;              // to turn the window into steps
  double alpha = 2.0;              // rolling-mean width 2 d (1 + alpha)
  BagnoldOptions bagnold;
  BurstOptions bursts;
  SteadyOptions steady;
};

// The first step whose profile the summary of a run ending at end_step averages: pass it
// as storage::ReadOptions::profiles_from_step to read only the profiles needed.
std::uint64_t summary_first_step(std::uint64_t end_step, const SummaryOptions& options);

// Averages the samples in the final window (ending at the last sample), fits Bagnold to
// the averaged v_x with the averaged profile's H, detects bursts in `energy` using the
// samples' H series. `rdf` (e.g. of the final state) is passed through. Throws
// std::invalid_argument if there are no samples.
RunSummary summarize(const std::vector<TimedProfile>& samples,
                     const std::vector<KineticEnergySample>& energy, const SummaryOptions& options,
                     std::optional<Rdf> rdf = std::nullopt);

}  // namespace chute::experiments
