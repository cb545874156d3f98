#include "core/test_fault.hpp"

#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>

namespace chute::core {

namespace {

constexpr const char* kVariable = "CHUTE_TEST_RANK_FAILURE";

struct Fault {
  int rank = 0;
  std::uint64_t step = 0;
  FaultPoint where = FaultPoint::step;
};

std::uint64_t number(const std::string& text, const std::string& value) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos)
    throw std::invalid_argument(std::string(kVariable) + "=\"" + value +
                                "\": expected RANK:STEP or RANK:STEP:prepare (non-negative "
                                "integers)");
  return std::stoull(text);
}

std::optional<Fault> parse(const char* raw) {
  if (!raw || !*raw) return std::nullopt;
  const std::string value(raw);
  const auto c1 = value.find(':');
  const auto c2 = c1 == std::string::npos ? c1 : value.find(':', c1 + 1);
  Fault f;
  f.rank = static_cast<int>(number(value.substr(0, c1), value));
  if (c1 == std::string::npos) number("", value);  // no step: malformed
  f.step = number(value.substr(c1 + 1, c2 == std::string::npos ? c2 : c2 - c1 - 1), value);
  if (c2 != std::string::npos) {
    if (value.substr(c2 + 1) != "prepare")
      throw std::invalid_argument(std::string(kVariable) + "=\"" + value +
                                  "\": the third field can only be \"prepare\"");
    f.where = FaultPoint::prepare;
  }
  return f;
}

}  // namespace

void test_fault(int rank, std::uint64_t first, std::uint64_t steps, FaultPoint where) {
  // read once: the environment of a run does not change while it runs
  static const std::optional<Fault> fault = parse(std::getenv(kVariable));
  if (!fault || fault->rank != rank || fault->where != where) return;
  if (fault->step < first || fault->step - first >= steps) return;
  throw std::runtime_error(std::string("test failure injected by ") + kVariable + " at step " +
                           std::to_string(fault->step) +
                           (where == FaultPoint::prepare ? " (preparing the call)" : ""));
}

}  // namespace chute::core
