// The burst catalogue of a stored run (experiments/burst_catalogue.hpp), read from its
// verified profiles.h5: the kinetic energy, every profile sample's phi_c(z) and H, and
// the run's own stored checkpoints (where a replay or fork of a burst begins). Works for a
// finished run, a run in progress (its samples up to the last checkpoint) and a run
// recorded before the layers' order existed.
#pragma once

#include <string>

#include "experiments/burst_catalogue.hpp"
#include "storage/run_store.hpp"

namespace chute::provenance {

// The defaults for this run: the manifest's output.burst_factor and particles.alpha.
experiments::CatalogueOptions catalogue_options(const storage::RunStore& store,
                                                const std::string& run_id);

experiments::BurstCatalogue run_burst_catalogue(const storage::RunStore& store,
                                                const std::string& run_id,
                                                const experiments::CatalogueOptions& options);

}  // namespace chute::provenance
