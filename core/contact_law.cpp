#include "core/contact_law.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

namespace chute::core {

std::string ContactParams::validate() const {
  std::ostringstream err;
  if (!(k_n > 0.0) || !std::isfinite(k_n))
    err << "ContactParams::k_n must be a finite number > 0";
  else if (!(restitution > 0.0 && restitution <= 1.0))
    err << "ContactParams::restitution must be in (0, 1]";
  else if (!(friction >= 0.0) || !std::isfinite(friction))
    err << "ContactParams::friction must be a finite number >= 0";
  else if (!(k_t_ratio >= 0.0) || !std::isfinite(k_t_ratio))
    err << "ContactParams::k_t_ratio must be a finite number >= 0";
  else if (!(tangential_damping >= 0.0) || !std::isfinite(tangential_damping))
    err << "ContactParams::tangential_damping must be a finite number >= 0";
  return err.str();
}

double ContactParams::damping_factor() const {
  const double l = std::log(restitution);
  return -2.0 * l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

double collision_time(const ContactParams& c, double m_eff) {
  const double eta = c.damping_factor() * std::sqrt(c.k_n * m_eff);
  const double h = eta / (2.0 * m_eff);
  return std::numbers::pi / std::sqrt(c.k_n / m_eff - h * h);
}

}  // namespace chute::core
