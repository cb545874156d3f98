#include "core/state.hpp"

#include <algorithm>
#include <numbers>
#include <numeric>

namespace chute::core {

void Particles::reserve(std::size_t n) {
  id.reserve(n);
  species.reserve(n);
  frozen.reserve(n);
  radius.reserve(n);
  mass.reserve(n);
  position.reserve(n);
  velocity.reserve(n);
  angular_velocity.reserve(n);
  force.reserve(n);
  torque.reserve(n);
  image_x.reserve(n);
  image_y.reserve(n);
}

std::size_t Particles::add(std::uint64_t pid, Species s, bool is_frozen, double r, double m,
                           const Vec3& x) {
  id.push_back(pid);
  species.push_back(s);
  frozen.push_back(is_frozen ? 1 : 0);
  radius.push_back(r);
  mass.push_back(m);
  position.push_back(x);
  velocity.push_back(Vec3::Zero());
  angular_velocity.push_back(Vec3::Zero());
  force.push_back(Vec3::Zero());
  torque.push_back(Vec3::Zero());
  image_x.push_back(0);
  image_y.push_back(0);
  return id.size() - 1;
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
  apply_order(id, order);
  apply_order(species, order);
  apply_order(frozen, order);
  apply_order(radius, order);
  apply_order(mass, order);
  apply_order(position, order);
  apply_order(velocity, order);
  apply_order(angular_velocity, order);
  apply_order(force, order);
  apply_order(torque, order);
  apply_order(image_x, order);
  apply_order(image_y, order);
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
