/// @file calibration_file.hpp
/// The follower's range calibration file (thesis 3.1.2, docs/follow.md), one entry per anchor in
/// anchor order:
///     {"anchors": [{"id": "a1", "bias_m": 0.584, "sigma_m": 0.041}, ...]}
/// Required per anchor: `id` (unique name), `bias_m` (b0), `sigma_m` (>= 0). Optional:
/// `bias_slope` (b1, default 0; > -1 so that the bias can be inverted), `bias_u_m`,
/// `bias_slope_u` (>= 0), `n_samples`, `n_rejected` (integers >= 0, n_rejected <= n_samples),
/// `status` (a SolveStatus name, default "ok"). An unknown key is an error naming its path
/// (`anchors[1].sigma`), as are a wrong type, a non-finite number or a broken rule.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "uwb/follow/calibration.hpp"
#include "uwb/io/error.hpp"

namespace uwb::io {

/// A calibration with the anchors' ids (same order as `calibration.anchors`).
struct CalibrationFile {
  std::vector<std::string> ids;
  follow::Calibration calibration;
};

CalibrationFile parse_calibration(std::string_view json_text, std::string_view file);
CalibrationFile read_calibration(const std::filesystem::path& path);
/// Throws std::invalid_argument when ids and anchors differ in number or a value is not finite.
std::string to_json(const CalibrationFile& cal);

}  // namespace uwb::io
