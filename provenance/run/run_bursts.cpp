#include "provenance/run/run_bursts.hpp"

#include <filesystem>
#include <stdexcept>

#include "provenance/manifest/canonical.hpp"
#include "provenance/run/fork.hpp"
#include "storage/flow_start.hpp"
#include "storage/profiles_h5.hpp"
#include "storage/profiles_integrity.hpp"

namespace chute::provenance {

experiments::CatalogueOptions catalogue_options(const storage::RunStore& store,
                                                const std::string& run_id) {
  const storage::RunStatus status = store.status(run_id);
  const Manifest m = recorded_manifest(status);
  experiments::CatalogueOptions o;
  o.energy.factor = m.output.burst_factor;
  o.order.alpha = m.particles.alpha;
  return o;
}

experiments::BurstCatalogue run_burst_catalogue(const storage::RunStore& store,
                                                const std::string& run_id,
                                                const experiments::CatalogueOptions& options) {
  const storage::RunStatus status = store.status(run_id);
  const auto path = store.profiles_path(run_id);
  if (!std::filesystem::is_regular_file(path))
    throw std::runtime_error("run " + run_id + " has no profile file " + path.string());
  storage::verify_run_profiles(path, status);
  const storage::ProfilesData data = storage::read_profiles(path);
  const CanonicalRecord record = recorded_record(status);
  // The run's own checkpoints, with their flow times (a fork to a smaller dt holds its
  // parent's start checkpoint at a step of the parent's dt: not one of its own).
  std::vector<std::pair<std::uint64_t, double>> checkpoints;
  const auto flow_start = storage::recorded_flow_start(store, status);
  if (flow_start)
    for (const auto& c : own_checkpoints(status, record.fork))
      if (c.step >= *flow_start && store.objects().contains(c.address))
        checkpoints.emplace_back(c.step,
                                 static_cast<double>(c.step - *flow_start) * record.manifest.run.dt);
  return experiments::catalogue_bursts(data.kinetic_energy, data.profiles, checkpoints, options);
}

}  // namespace chute::provenance
