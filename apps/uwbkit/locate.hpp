// The locate engine behind `uwbkit locate` and `uwbkit demo`: epochs of range / tdoa records
// in, one position record per epoch out (rules in cmd_locate.cpp's header comment).
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common.hpp"
#include "uwb/core/records.hpp"
#include "uwb/solve/epochs.hpp"
#include "uwb/solve/problem.hpp"

namespace uwbkit {

struct LocateConfig {
  std::string solver = "gn";  ///< lls | wls | gn | lm | robust
  int dim = 3;
  std::optional<double> height;  ///< known tag height: dim 2 with z fixed
  double window_s = 0.1;
  double sigma_m = 0.1;  ///< default range / TOA sigma
  /// wls / gn / lm: a fix whose residual chi-square lies above this quantile is `inconsistent`
  /// (1: no test); the robust solver's RobustOptions::consistency_probability by default
  double consistency_probability = uwb::solve::RobustOptions{}.consistency_probability;
  uwb::solve::Repeats repeats = uwb::solve::Repeats::kClose;  ///< a repeated anchor (pair): epochs.hpp
};

struct LocateOutput {
  std::vector<uwb::PositionRecord> fixes;  ///< sorted by time
  std::size_t range_epochs = 0, diff_epochs = 0;
  std::map<std::string, std::size_t> by_status;
  std::map<std::string, std::size_t> ignored;  ///< record types that are not range/tdoa
  int dim = 3;
};

/// Solves every epoch of `records` (anchors must be in `site`: run io::check_anchors first).
LocateOutput locate(const uwb::Site& site, const std::vector<uwb::Record>& records,
                    const LocateConfig& cfg, Progress* progress = nullptr);

}  // namespace uwbkit
