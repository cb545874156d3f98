// The complete dynamical state of a chute simulation, in canonical form.
//
// This is the value that checkpoints store, digests hash and observables read. Particles
// are sorted by id and contact histories by their id pair, so two states are equal iff
// their bytes are equal. The engine (Simulation) keeps its own memory order for speed and
// converts to and from this form.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace chute::core {

using Vec3 = Eigen::Vector3d;

enum class Species : std::uint8_t { fine = 0, coarse = 1 };

// Periodic in x and y over [0, lx) x [0, ly); z is open (free surface above, base below).
struct Box {
  double lx = 0.0;
  double ly = 0.0;
};

// Structure of arrays; index k describes one particle in every array. Every member is also
// a line of core/particle_fields.hpp, which tells permute, the digest, the MPI records, the
// checkpoint and the text formats what to do with it (the build refuses a member missing
// there).
struct Particles {
  std::vector<std::uint64_t> id;
  std::vector<Species> species;
  std::vector<std::uint8_t> frozen;  // 1: never integrated, still a full contact partner
  std::vector<double> radius;
  std::vector<double> mass;
  std::vector<Vec3> position;  // wrapped into the box in x and y
  std::vector<Vec3> velocity;
  std::vector<Vec3> angular_velocity;
  std::vector<Vec3> force;            // last evaluated total force (contacts + gravity)
  std::vector<Vec3> torque;           // last evaluated total torque
  std::vector<std::int32_t> image_x;  // periodic crossings, for unwrapped trajectories
  std::vector<std::int32_t> image_y;

  std::size_t size() const { return id.size(); }
  void reserve(std::size_t n);
  // Appends a particle at rest with zero force; returns its index.
  std::size_t add(std::uint64_t pid, Species s, bool is_frozen, double r, double m, const Vec3& x);
  // Reorders every array so that entry k becomes old entry order[k].
  void permute(const std::vector<std::size_t>& order);
};

// Tangential spring of a touching pair. id_a < id_b; the displacement is the one seen by
// particle a (contact normal pointing from b to a). Seen from b it is the negative.
struct PairHistory {
  std::uint64_t id_a = 0;
  std::uint64_t id_b = 0;
  Vec3 displacement = Vec3::Zero();
};

// Tangential spring of a particle touching the flat wall.
struct WallHistory {
  std::uint64_t id = 0;
  Vec3 displacement = Vec3::Zero();
};

struct State {
  std::uint64_t step = 0;  // time = step * dt
  Box box;
  Particles particles;                    // sorted by id
  std::vector<PairHistory> pair_history;  // touching pairs, sorted by (id_a, id_b)
  std::vector<WallHistory> wall_history;  // touching particles, sorted by id

  // Sorts particles by id and histories by ids; idempotent.
  void canonicalize();
};

// Mass of a sphere of radius r at the material density of this project (1).
double sphere_mass(double radius);

}  // namespace chute::core
