#include "provenance/run/start_sources.hpp"

#include "experiments/chute_pile.hpp"
#include "experiments/chute_setup.hpp"
#include "provenance/manifest/manifest_adapters.hpp"

namespace chute::provenance {

core::Simulation settled_pile(const Manifest& m, const StartCallbacks& callbacks) {
  auto notice = [&](const std::string& text) {
    if (callbacks.notice) callbacks.notice(text);
  };
  experiments::Pile pile = experiments::build_pile(pile_spec(m));
  const std::uint64_t mobile = pile.blocks.fine + pile.blocks.coarse;
  notice("pile: " + std::to_string(pile.state.particles.size()) + " particles (" +
         std::to_string(pile.base_count) + " base, " + std::to_string(pile.blocks.fine) +
         " fine, " + std::to_string(pile.blocks.coarse) + " coarse), f_c = " +
         std::to_string(experiments::coarse_mass_fraction(pile.blocks, m.particles.alpha)));
  core::Simulation sim(pile.state, simulation_params(m, /*tilted=*/false));
  sim.evaluate_forces();
  const experiments::SettleSpec spec = settle_spec(m);
  const std::uint64_t max_steps = experiments::settle_max_steps(spec);
  const auto report =
      experiments::settle(sim, spec, mobile, [&](std::uint64_t step, double ke) {
        if (callbacks.settling) callbacks.settling(sim, step, max_steps, ke);
      });
  notice("settled after " + std::to_string(report.steps) + " steps" +
         (report.converged ? "" : " (kinetic energy still above threshold at settle_max_time)"));
  sim.set_params(simulation_params(m, /*tilted=*/true));
  return sim;
}

core::Simulation data_file_start(const core::State& state, const Manifest& m) {
  core::Simulation sim(state, simulation_params(m, /*tilted=*/true));
  sim.evaluate_forces();
  return sim;
}

}  // namespace chute::provenance
