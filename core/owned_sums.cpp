#include "core/owned_sums.hpp"

#include <map>
#include <mutex>
#include <stdexcept>

namespace chute::core {
namespace {

struct Registry {
  std::mutex lock;
  std::map<std::string, OwnedSumsFn> functions{{kKineticEnergySums, &kinetic_energy_sums}};
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

void register_owned_sums(const std::string& name, OwnedSumsFn fn) {
  Registry& r = registry();
  const std::lock_guard<std::mutex> hold(r.lock);
  const auto [it, added] = r.functions.emplace(name, fn);
  if (!added && it->second != fn)
    throw std::logic_error("register_owned_sums: \"" + name + "\" names another function");
}

OwnedSumsFn find_owned_sums(const std::string& name) {
  Registry& r = registry();
  const std::lock_guard<std::mutex> hold(r.lock);
  const auto it = r.functions.find(name);
  if (it == r.functions.end())
    throw std::invalid_argument("no sums named \"" + name + "\" are registered on this rank");
  return it->second;
}

std::vector<ExactSum> kinetic_energy_sums(const Particles& p, std::size_t owned, const Box&,
                                          const std::string&) {
  std::vector<ExactSum> out(2);
  for (std::size_t i = 0; i < owned; ++i) {
    if (p.frozen[i] != 0) continue;
    const double m = p.mass[i];
    const double inertia = 0.4 * m * p.radius[i] * p.radius[i];
    out[0].add(0.5 * m * p.velocity[i].squaredNorm());
    out[1].add(0.5 * inertia * p.angular_velocity[i].squaredNorm());
  }
  return out;
}

}  // namespace chute::core
