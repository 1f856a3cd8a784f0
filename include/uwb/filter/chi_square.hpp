/// @file chi_square.hpp
/// The chi-square distribution function and quantile of uwb/core/chi_square.hpp under the
/// names the filters have used (uwb::filter::chi_square_*). The implementation lives in core
/// so that the solvers (a floor below filter) can test residuals with it too.
#pragma once

#include "uwb/core/chi_square.hpp"

namespace uwb::filter {

using uwb::chi_square_cdf;
using uwb::chi_square_quantile;
using uwb::chi_square_sf;

}  // namespace uwb::filter
