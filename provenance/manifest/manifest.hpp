// A run's manifest: every parameter and seed that determines its result.
//
// Read from TOML (optionally naming a preset whose values it overrides), validated, and
// completed with defaults, so after parsing every field below holds a meaningful value.
// The canonical form and the run id are in canonical.hpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/contact_law.hpp"
#include "experiments/chute_setup.hpp"

namespace chute::provenance {

struct ParticlesSection {
  double alpha = 2.0;                 // coarse/fine mean diameter ratio, >= 1
  double coarse_mass_fraction = 0.5;  // f_c in [0, 1]
  double size_spread = 0.10;          // +- fraction of each species' mean diameter, [0, 0.5)
  std::uint64_t seed = 1;
};

struct GeometrySection {
  double length = 20.0;                // x (flow), fine diameters
  double width = 10.0;                 // y (span)
  double resting_height = 20.0;        // combined thickness of fine + coarse blocks
  double base_coarse_coverage = 0.28;  // share of base area covered by frozen coarse
  // The frozen base's fines: their mean diameter in units of d, and their arrangement,
  // "jittered" (a hexagonal monolayer jittered in x, y and height: a rough disordered base,
  // the stand-in for the paper's jammed packing), "hexagonal" or "square" (flat lattices).
  double base_diameter = 1.0;
  std::string base_layout = "jittered";
};

struct RunSection {
  double angle_deg = 22.0;
  double dt = 5.0e-5;
  double duration = 10.0;                 // flowing time after settling, sqrt(d/g)
  double checkpoint_every = 0.0;          // time units; 0: only at the end
  double settle_max_time = 20.0;          // upper bound on the settling stage
  // Settled when KE per mobile particle < this (m g d).
  double settle_kinetic_energy = experiments::kSettledKineticEnergy;
};

struct OutputSection {
  double profile_every = 1.0;            // time between profile samples
  double bin_width = 0.01;               // z-bin width for phi, phi_c, v_x
  double variance_bin_width = 0.5;       // coarser bins for velocity variances
  double average_window = 5.0;           // time-average over the final window
  double kinetic_energy_every = 0.1;     // time series interval
  double snapshot_every = 0.0;           // 0: no snapshots
  std::string snapshot_format = "dump";  // "dump" (LAMMPS dump custom) or "xyz" (extended XYZ)
  bool snapshot_compress = false;        // zstd
  double bagnold_phi0 = 0.581;
  double burst_factor = 3.0;  // KE above this many times the robust baseline
  // How the profile and kinetic-energy samples add their particles' terms: "id-order"
  // (doubles in particle-id order; one process gathers the state for each sample) or
  // "exact" (experiments/sampling_sums.hpp: each rank sums its own particles exactly, no
  // gather, the same bits on any ranks; other last bits than "id-order").
  std::string summation = "id-order";
};

// The start of the run: the built pile (default) or a LAMMPS data file (atom_style sphere).
// The pile's layout is the paper's coarse-on-fine stack, its inverse, or a homogeneous
// mixture (the paper checked its results from mixtures too).
// From a data file the settling stage is skipped: the file is taken as the settled (or
// flowing) start, and the run tilts and flows from it; particles.* and geometry.* then do
// not describe the start. Type lists are comma-separated LAMMPS types, e.g. "1,3"; the
// defaults are the types chute export-lammps writes (1 fine, 2 coarse, 3/4 their frozen
// base). They and the digest only matter when lammps_data is set.
struct InitialSection {
  std::string layout = "stacked";  // the built pile: "stacked", "inverted" or "mixed"
  std::string lammps_data;         // path, relative to the manifest's folder; "": build the pile
  std::string lammps_data_sha256;  // the file's SHA-256, filled when the file is loaded
  std::string fine_types = "1,3";
  std::string coarse_types = "2,4";
  std::string frozen_types = "3,4";
};

// What a new run may cost (provenance/manifest/size_limits.hpp). Not part of the canonical manifest
// or the run id: these decide what is allowed, not what is computed. TOML [limits].
struct LimitsSection {
  std::uint64_t max_particles = 10'000'000;
  std::uint64_t max_steps = 10'000'000'000;
  double max_memory_gib = 32.0;
  double max_disk_gib = 64.0;  // checkpoints, snapshots and profiles written (estimated)
};

struct Manifest {
  std::string preset;  // empty: none
  ParticlesSection particles;
  GeometrySection geometry;
  core::ContactParams contact;
  RunSection run;
  OutputSection output;
  InitialSection initial;
  LimitsSection limits;
};

// A manifest problem: names the file, the key and what was expected.
class ManifestError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Parses and validates; throws ManifestError. Resolution order: the defaults above, then
// the named preset's values (provenance/manifest/presets.hpp), then the manifest's own keys.
// Messages start with "file:line:col: key: ..." (or "file: ..." for whole-manifest checks).
Manifest load_manifest(const std::filesystem::path& file);
Manifest parse_manifest(const std::string& toml_text, const std::string& source_name);

// Whole-manifest checks, run after every key's own range check (which covers the contact
// law's ranges): the LAMMPS type map, the box size against the interaction range, and the
// time step against the collision time. Throws ManifestError whose message starts with
// `source_name`.
void validate_manifest(const Manifest& m, const std::string& source_name);

// The time-step bound of validate_manifest: dt_max = t_c / 50 with t_c the duration of
// the fastest collision, between the two smallest fine particles (radius
// 0.5 * (1 - size_spread), density 1).
// The limit covers every stiffness and damping: t is the shortest of the collision time,
// the tangential spring's half period and each dashpot's stopping time m / eta, and
// dt_max = t / 50.
struct StabilityLimit {
  double collision_time;
  double dt_max;
  double shortest_time;     // t
  std::string shortest_by;  // which time it is: "normal collision", "tangential spring", ...
};
StabilityLimit stability_limit(const Manifest& m);
// The same for a pair of reduced mass m_eff (the two lightest particles of a data file).
StabilityLimit stability_limit(const core::ContactParams& c, double m_eff);

// The smallest length and width the box may have: twice the largest interaction range,
// 2 * (2 r_max + 0.5) with r_max = alpha (1 + size_spread) / 2 the largest coarse radius.
double minimum_box_side(const Manifest& m);

// `m` with `section.key=value` assignments applied in order (`chute fork --set`), each
// value read as a TOML value (a bare word is taken as a string), then validated as a
// manifest. Throws ManifestError naming the assignment and the key; `m` is unchanged.
// The preset is not re-resolved: `m` already spells out every value, so setting
// particles.alpha does not move the paper preset's box length (set geometry.length too).
Manifest with_overrides(const Manifest& m, const std::vector<std::string>& assignments);

// The fully resolved manifest as TOML, one section per table, floats as the shortest
// decimal that reads back to the same bits: parse_manifest of this text gives `m` again,
// preset name included (every key is spelled out, so the preset no longer decides any).
std::string describe(const Manifest& m);

}  // namespace chute::provenance
