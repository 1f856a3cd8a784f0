// Range multilateration entry points (thesis eq. (3.3)-(3.5), (3.11)-(3.13)): thin wrappers that
// dispatch to the single implementation in fixed_multilateration.hpp.
#include "uwb/solve/multilateration.hpp"

#include "uwb/solve/detail/range_dispatch.hpp"

namespace uwb::solve {

Result solve_linear(std::span<const RangeObs> obs, const Options& opts) {
  return detail::with_range_solver(obs, opts, [](const auto& s) {
    return detail::to_result(s, s.linear());
  });
}

Result solve_wls(std::span<const RangeObs> obs, const Options& opts) {
  return detail::with_range_solver(obs, opts, [](const auto& s) {
    return detail::to_result(s, s.wls());
  });
}

Result solve_gauss_newton(std::span<const RangeObs> obs, const Options& opts,
                          const Vec3* initial) {
  return detail::with_range_solver(obs, opts, [initial](const auto& s) {
    return detail::to_result(s, s.gauss_newton(initial));
  });
}

Result solve_levenberg_marquardt(std::span<const RangeObs> obs, const Options& opts,
                                 const Vec3* initial) {
  return detail::with_range_solver(obs, opts, [initial](const auto& s) {
    return detail::to_result(s, s.levenberg_marquardt(initial));
  });
}

}  // namespace uwb::solve
