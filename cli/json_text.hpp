// The JSON the verbs print or hand to their figure scripts (`bursts --json`, `ensemble
// --plot`): numbers at full precision, null where a value is undefined (NaN).
#pragma once

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace chute::cli {

inline std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// [f(v[0]),f(v[1]),...]
template <class T, class F>
std::string json_array(const std::vector<T>& v, F f) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? "," : "") + f(v[i]);
  return out + "]";
}

inline std::string json_array(const std::vector<double>& v) {
  return json_array(v, json_number);
}

}  // namespace chute::cli
