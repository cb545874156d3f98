// A mean and its standard error as a table shows them: "0.6331 +- 0.0042", the error to two
// significant digits and the mean to the same decimal place (more digits than the error
// allows would be noise). A mean without an error prints alone, a missing one as "-".
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace chute::cli {

inline std::string mean_with_error(double mean, double error) {
  if (!std::isfinite(mean)) return "-";
  char buf[64];
  if (!std::isfinite(error) || error < 0.0) {
    std::snprintf(buf, sizeof buf, "%.4g", mean);
  } else if (error == 0.0) {
    std::snprintf(buf, sizeof buf, "%.4g +- 0", mean);
  } else {
    const int decimals = std::clamp(1 - static_cast<int>(std::floor(std::log10(error))), 0, 12);
    std::snprintf(buf, sizeof buf, "%.*f +- %.*f", decimals, mean, decimals, error);
  }
  return buf;
}

}  // namespace chute::cli
