#include "tiled_start.hpp"

#include <cmath>
#include <cstdio>

#include "core/simulation.hpp"
#include "experiments/chute_pile.hpp"

namespace chute::bench {
namespace {

// The settling model: vertical gravity, softer contacts, a larger step, e = settle_e.
core::SimulationParams settling_params(const TiledStart& o, const experiments::ChuteModel& m) {
  experiments::ChuteModel soft = m;
  soft.contact.k_n = o.settle_k_n;
  soft.contact.restitution = o.settle_e;
  soft.dt = o.settle_dt;
  return experiments::simulation_params(soft, /*tilted=*/false);
}

// Copies of a settled tile side by side: the pile of a large box for the settling cost
// of a small one. Each copy's ids are offset by the tile's particle count; contact
// histories are dropped (a data file carries none either).
core::State tiled(const core::State& tile, int kx, int ky) {
  core::State out;
  out.box = {tile.box.lx * kx, tile.box.ly * ky};
  const core::Particles& p = tile.particles;
  const std::uint64_t n = p.size();
  out.particles.reserve(n * kx * ky);
  for (int ty = 0; ty < ky; ++ty)
    for (int tx = 0; tx < kx; ++tx)
      for (std::size_t k = 0; k < n; ++k) {
        const std::uint64_t copy = static_cast<std::uint64_t>(ty * kx + tx);
        const core::Vec3 x(p.position[k].x() + tx * tile.box.lx,
                           p.position[k].y() + ty * tile.box.ly, p.position[k].z());
        out.particles.add(copy * n + p.id[k], p.species[k], p.frozen[k] != 0, p.radius[k],
                          p.mass[k], x);
        out.particles.velocity.back() = p.velocity[k];
        out.particles.angular_velocity.back() = p.angular_velocity[k];
      }
  out.canonicalize();
  return out;
}

experiments::Pile tile_pile(const TiledStart& o) {
  experiments::PileSpec spec;
  spec.alpha = o.alpha;
  spec.coarse_mass_fraction = o.fc;
  spec.length = o.length / o.tile_x;
  spec.width = o.width / o.tile_y;
  spec.resting_height = o.height;
  spec.base_coarse_coverage = o.coverage;
  spec.seed = o.seed;
  experiments::Pile pile = experiments::build_pile(spec);
  std::fprintf(stderr, "tile: %zu particles (%llu base, %llu fine, %llu coarse)\n",
               pile.state.particles.size(), static_cast<unsigned long long>(pile.base_count),
               static_cast<unsigned long long>(pile.blocks.fine),
               static_cast<unsigned long long>(pile.blocks.coarse));
  return pile;
}

}  // namespace

core::State build_tiled_start(const TiledStart& o, const experiments::ChuteModel& model) {
  const experiments::Pile pile = tile_pile(o);
  experiments::SettleSpec settling;
  settling.dt = o.settle_dt;
  settling.max_time = o.settle_time;
  core::Simulation tile(pile.state, settling_params(o, model));
  tile.evaluate_forces();
  const auto r = experiments::settle(tile, settling, pile.blocks.fine + pile.blocks.coarse);
  std::fprintf(stderr, "tile settled after %llu steps, KE/particle %.3g\n",
               static_cast<unsigned long long>(r.steps), r.kinetic_energy_per_particle);
  // Stiffen the contacts to the timed k_n in ten steps of 10^(1/10), still dissipative, so
  // the soft overlaps relax instead of exploding: a sudden 10x stiffer pack boils (|v| ~
  // 0.4) and keeps only a few percent of its contacts.
  const double k_n = model.contact.k_n;
  for (int stage = 1; stage <= 10; ++stage) {
    core::SimulationParams sp = settling_params(o, model);
    sp.contact.k_n = o.settle_k_n * std::pow(k_n / o.settle_k_n, stage / 10.0);
    sp.dt = model.dt;
    tile.set_params(sp);
    tile.advance(1000);
  }
  const double mobile = static_cast<double>(pile.blocks.fine + pile.blocks.coarse);
  std::fprintf(stderr, "tile stiffened to k_n %g: KE/particle %.3g, %zu touching pairs\n", k_n,
               tile.kinetic_energy() / mobile, tile.stats().touching_pairs);
  core::Simulation sim(tiled(tile.state(), o.tile_x, o.tile_y),
                       experiments::simulation_params(model, /*tilted=*/true));
  sim.evaluate_forces();
  sim.advance(o.flow);
  std::fprintf(stderr, "tiled %dx%d and flowed %llu steps: %zu particles, KE %.4g, %zu touching\n",
               o.tile_x, o.tile_y, static_cast<unsigned long long>(o.flow), sim.particles().size(),
               sim.kinetic_energy(), sim.stats().touching_pairs);
  return sim.state();
}

}  // namespace chute::bench
