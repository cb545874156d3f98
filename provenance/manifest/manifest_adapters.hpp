// A manifest in the terms of the layers below: the option structs of experiments/ (and the
// snapshot options of storage/) filled from a Manifest. Neither knows a manifest, so this
// is the one place that knows which manifest key feeds which parameter of the pile, the
// engine, the grid, settling and the snapshots.
#pragma once

#include "core/simulation.hpp"
#include "experiments/chute_pile.hpp"
#include "experiments/chute_setup.hpp"
#include "experiments/observables_summary.hpp"
#include "experiments/profiles.hpp"
#include "experiments/sampling_sums.hpp"
#include "provenance/manifest/manifest.hpp"
#include "storage/snapshot_writer.hpp"

namespace chute::provenance {

experiments::PileSpec pile_spec(const Manifest& m);

// contact.*, run.dt and run.angle_deg.
experiments::ChuteModel chute_model(const Manifest& m);

// The engine parameters of the manifest, gravity tilted to the chute angle or vertical.
core::SimulationParams simulation_params(const Manifest& m, bool tilted);

// The profile grid every sample of the run shares (experiments::profile_grid).
experiments::ProfileGrid profile_grid(const Manifest& m);

// run.dt, run.settle_max_time and run.settle_kinetic_energy.
experiments::SettleSpec settle_spec(const Manifest& m);

// The end-of-run summary's options: the averaging window, dt, alpha, the Bagnold fit's
// phi0 and angle, the burst threshold.
experiments::SummaryOptions summary_options(const Manifest& m);

// output.snapshot_format and output.snapshot_compress.
storage::SnapshotOptions snapshot_options(const Manifest& m);

// output.summation.
experiments::Summation summation(const Manifest& m);

}  // namespace chute::provenance
