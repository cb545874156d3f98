// The paper's initial configuration: a frozen rough base, a block of fines, and a block of
// coarse particles on top (Methods of the paper). The paper also checked its results from
// homogeneous mixtures; `mixed` builds one, and `inverted` puts the coarse block underneath.
#pragma once

#include <cstdint>
#include <string>

#include "core/state.hpp"

namespace chute::experiments {

enum class Layout {
  stacked,   // coarse block on the fine block (the paper's start: usual segregation)
  inverted,  // fine block on the coarse block
  mixed,     // one block, coarse and fines placed at random on a common lattice
};
// "stacked", "inverted", "mixed" (the manifest's initial.layout); throws otherwise.
Layout parse_layout(const std::string& name);

// The frozen base's fines (the manifest's geometry.base_layout).
enum class BaseLayout {
  jittered,   // a hexagonal monolayer jittered by +-0.15 D in x, y and +-0.35 D in height
  hexagonal,  // a flat hexagonal lattice of spacing D
  square,     // a flat square lattice of spacing D
};
BaseLayout parse_base_layout(const std::string& name);

struct PileSpec {
  double alpha = 2.0;                 // coarse/fine mean diameter ratio
  double coarse_mass_fraction = 0.5;  // f_c = N_c a^3 / (N_f + N_c a^3)
  double size_spread = 0.10;          // diameters uniform in mean * [1 - s, 1 + s]
  std::uint64_t seed = 1;
  double length = 20.0;                // x, periodic
  double width = 10.0;                 // y, periodic
  double resting_height = 20.0;        // combined settled thickness of both blocks
  double base_coarse_coverage = 0.28;  // share of the base area under frozen coarse spheres
  double base_diameter = 1.0;          // D: the base fines' mean diameter, units of d
  BaseLayout base_layout = BaseLayout::jittered;
  double resting_packing = 0.60;       // packing fraction assumed for the settled blocks
  Layout layout = Layout::stacked;
};

// Particle counts of the two mobile blocks, chosen so that f_c (by the count formula) is as
// close to the requested value as whole particles allow.
struct BlockCounts {
  std::uint64_t fine = 0;
  std::uint64_t coarse = 0;
};
BlockCounts block_counts(const PileSpec& spec);

// f_c of given counts: N_c a^3 / (N_f + N_c a^3).
double coarse_mass_fraction(const BlockCounts& n, double alpha);

struct Pile {
  core::State state;         // unsettled: blocks on loose lattices above the base
  std::uint64_t base_count;  // ids [0, base_count) are the frozen base
  BlockCounts blocks;
  double base_top;  // highest point of the base
};

// Builds the unsettled pile. Ids: base first, then fines, then coarse. Every random draw is
// keyed by (seed, particle id, purpose), so a given particle is the same whatever else
// changes in the order of construction.
Pile build_pile(const PileSpec& spec);

}  // namespace chute::experiments
