#include "core/contact_law.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

namespace chute::core {

std::string ContactParams::validate() const {
  for (const ContactParamRule& rule : kContactParamRules) {
    if (!rule.allowed(this->*rule.field)) {
      std::ostringstream err;
      err << "ContactParams::" << rule.name << " must be " << rule.expected << " (got "
          << this->*rule.field << ")";
      return err.str();
    }
  }
  return {};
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
