// chute run MANIFEST.toml: build the pile, settle, tilt, flow; print the final digest.
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "cli/progress.hpp"
#include "cli/verbs.hpp"
#include "core/digest.hpp"
#include "core/simulation.hpp"
#include "experiments/chute_pile.hpp"
#include "experiments/chute_setup.hpp"
#include "provenance/manifest.hpp"

namespace chute::cli {

namespace {

struct RunOptions {
  std::string manifest;
  int threads = 0;
  long long steps = -1;
};

int run(const RunOptions& o) {
  if (o.threads > 0) omp_set_num_threads(o.threads);
  const provenance::Manifest m = provenance::load_manifest(o.manifest);
  experiments::Pile pile = experiments::build_pile(experiments::pile_spec(m));
  const std::size_t n = pile.state.particles.size();
  const std::uint64_t mobile = pile.blocks.fine + pile.blocks.coarse;
  std::fprintf(stderr, "pile: %zu particles (%llu base, %llu fine, %llu coarse), f_c = %.4f\n", n,
               static_cast<unsigned long long>(pile.base_count),
               static_cast<unsigned long long>(pile.blocks.fine),
               static_cast<unsigned long long>(pile.blocks.coarse),
               experiments::coarse_mass_fraction(pile.blocks, m.particles.alpha));

  core::Simulation sim(pile.state, experiments::simulation_params(m, /*tilted=*/false));
  sim.evaluate_forces();
  const auto settle_max = static_cast<std::uint64_t>(std::llround(m.run.settle_max_time / m.run.dt));
  Progress settling("settling", settle_max, n);
  const auto report = experiments::settle(sim, m, mobile, [&](std::uint64_t s, double ke) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "KE/particle %.3g", ke);
    settling.update(s, buf);
  });
  std::fprintf(stderr, "\nsettled after %llu steps (KE/particle %.3g%s)\n",
               static_cast<unsigned long long>(report.steps), report.kinetic_energy_per_particle,
               report.converged ? "" : ", not below threshold: stopped at settle_max_time");

  sim.set_params(experiments::simulation_params(m, /*tilted=*/true));
  const std::uint64_t flow_steps =
      o.steps >= 0 ? static_cast<std::uint64_t>(o.steps)
                   : static_cast<std::uint64_t>(std::llround(m.run.duration / m.run.dt));
  Progress flowing("flowing", flow_steps, n);
  const std::uint64_t chunk = 200;
  for (std::uint64_t done = 0; done < flow_steps;) {
    const std::uint64_t k = std::min(chunk, flow_steps - done);
    sim.advance(k);
    done += k;
    char buf[64];
    std::snprintf(buf, sizeof buf, "KE %.4g", sim.kinetic_energy());
    flowing.update(done, buf);
  }
  flowing.finish("");
  std::printf("digest %s\n", core::to_hex(core::state_digest(sim.state())).c_str());
  return 0;
}

}  // namespace

void register_run(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "Build the pile from a manifest, settle, tilt and flow");
  auto o = std::make_shared<RunOptions>();
  cmd->add_option("manifest", o->manifest, "Manifest (TOML)")->required();
  cmd->add_option("--threads", o->threads, "OpenMP threads (results do not depend on it)");
  cmd->add_option("--steps", o->steps, "Flowing steps to run (default: run.duration / run.dt)");
  cmd->callback([o] { set_exit_code(run(*o)); });
}

}  // namespace chute::cli
