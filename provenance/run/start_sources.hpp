// Where a run's first flowing state comes from: the start sources of the run pipeline.
//   - a new pile, built, settled under vertical gravity and tilted (settled_pile);
//   - a LAMMPS data file, taken as an already settled start (data_file_start);
//   - a stored checkpoint, restored and verified against its recorded digest
//     (storage::read_verified_checkpoint), which is also how a fork starts: from its
//     parent's checkpoint.
// `chute run` and `chute export-lammps` build their starts here, so the state a run
// records at its flow start is the state export-lammps writes for the same manifest.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "core/simulation.hpp"
#include "provenance/manifest/manifest.hpp"

namespace chute::provenance {

struct StartCallbacks {
  std::function<void(const std::string&)> notice;  // one-line messages for the user
  // At every settling check: the simulation, its step, the settling step limit and the
  // kinetic energy per mobile particle. May throw to abandon the start.
  std::function<void(const core::Simulation& sim, std::uint64_t step, std::uint64_t max_steps,
                     double kinetic_energy)>
      settling;
};

// The manifest's pile, settled, then tilted. Tilting is a change of gravity only: the
// forces of the last settling step stay the state's forces, exactly as a checkpoint taken
// at the flow start holds them.
core::Simulation settled_pile(const Manifest& m, const StartCallbacks& callbacks = {});

// A data file's state as a flowing start: no settling; its forces are evaluated once under
// tilted gravity, as LAMMPS's setup does before the first step.
core::Simulation data_file_start(const core::State& state, const Manifest& m);

}  // namespace chute::provenance
