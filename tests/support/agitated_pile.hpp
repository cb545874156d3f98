// A bidisperse alpha = 4 pile of a few thousand particles, made dense and agitated: radii
// swollen 12 % so neighbours overlap, random velocities and spins. Under tilted gravity its
// contacts open, slide and close from the first step. The determinism tests run it on many
// thread counts and memory orders; the golden-digest test pins its digest.
#pragma once

#include "core/rng.hpp"
#include "core/state.hpp"
#include "experiments/chute_pile.hpp"

namespace chute::test {

// The default 24 x 20 is the pile the golden digest pins; a wider one serves rank grids
// whose sub-domains would be narrower than the ghost width (5.0 here) in 20.
inline core::State agitated_pile(double length = 24.0, double width = 20.0) {
  experiments::PileSpec spec;
  spec.alpha = 4.0;
  spec.coarse_mass_fraction = 0.5;
  spec.length = length;
  spec.width = width;
  spec.resting_height = 6.0;
  spec.seed = 11;
  core::State s = experiments::build_pile(spec).state;
  auto& p = s.particles;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.frozen[k]) continue;
    p.radius[k] *= 1.12;
    p.mass[k] = core::sphere_mass(p.radius[k]);
    for (int c = 0; c < 3; ++c) {
      p.velocity[k][c] = core::uniform(-0.5, 0.5, 5, p.id[k], core::Purpose::test, c);
      p.angular_velocity[k][c] = core::uniform(-2, 2, 5, p.id[k], core::Purpose::test, 3 + c);
    }
  }
  return s;
}

}  // namespace chute::test
