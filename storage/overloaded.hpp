// The usual "overloaded lambdas" helper for std::visit over event variants.
#pragma once

namespace chute::storage {

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

}  // namespace chute::storage
