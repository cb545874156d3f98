#include "core/state.hpp"

#include "core/particle_fields.hpp"

#include <algorithm>
#include <numbers>
#include <numeric>

namespace chute::core {

void Particles::reserve(std::size_t n) {
  for_each_field([&](const auto& f) { f.of(*this).reserve(n); });
}

std::size_t Particles::add(std::uint64_t pid, Species s, bool is_frozen, double r, double m,
                           const Vec3& x) {
  // every array grows by one zero (a particle at rest, no force, no crossings) ...
  for_each_field([&](const auto& f) { f.of(*this).push_back(zero_of(f)); });
  // ... then the arguments fill in what they give
  const std::size_t k = id.size() - 1;
  id[k] = pid;
  species[k] = s;
  frozen[k] = is_frozen ? 1 : 0;
  radius[k] = r;
  mass[k] = m;
  position[k] = x;
  return k;
}

namespace {
template <class T>
void apply_order(std::vector<T>& v, const std::vector<std::size_t>& order) {
  std::vector<T> out;
  out.reserve(order.size());
  for (std::size_t k : order) out.push_back(v[k]);
  v.swap(out);
}
}  // namespace

void Particles::permute(const std::vector<std::size_t>& order) {
  for_each_field([&](const auto& f) { apply_order(f.of(*this), order); });
}

void State::canonicalize() {
  std::vector<std::size_t> order(particles.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return particles.id[a] < particles.id[b]; });
  particles.permute(order);
  std::sort(pair_history.begin(), pair_history.end(), [](const auto& a, const auto& b) {
    return a.id_a != b.id_a ? a.id_a < b.id_a : a.id_b < b.id_b;
  });
  std::sort(wall_history.begin(), wall_history.end(),
            [](const auto& a, const auto& b) { return a.id < b.id; });
}

double sphere_mass(double radius) {
  return 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
}

}  // namespace chute::core
