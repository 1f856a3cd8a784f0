// `uwbkit calibrate RECORDS -o calibration.json`: the range calibration of thesis 3.1.2 - each
// anchor's bias and sigma from its `range` records against the true distance, which comes from
// the `truth` records of the tag and the anchor (a simulation's output, or a motion-capture
// recording converted to truth records), interpolated at each range's time. Writes the
// calibration file `uwbkit follow --calibration` loads (docs/follow.md). The pairing and the fit
// are uwb::follow::pair_ranges_with_truth and calibrate_anchor (follow/calibration.hpp).
#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "command.hpp"
#include "common.hpp"
#include "uwb/follow/calibration.hpp"
#include "uwb/io/calibration_file.hpp"

namespace uwbkit {
namespace {

struct CalibrateArgs {
  std::string records;
  std::string out;
  std::string tag;
  std::vector<std::string> anchors;
  bool affine = false;
  double trim = 0.0025;
  bool lenient = false;
};

int run_calibrate(const CalibrateArgs& a) {
  if (!(a.trim >= 0 && a.trim < 0.25)) throw std::invalid_argument("--trim: must be in [0, 0.25)");
  uwb::io::ReadReport report;
  const std::vector<uwb::Record> records = read_records(a.records, a.lenient, report);
  std::fprintf(stderr, "calibrate: %s\n", report.summary().c_str());
  std::map<std::string, std::vector<uwb::TruthRecord>> truth;
  std::vector<uwb::RangeRecord> ranges;
  std::set<std::string> tags;
  std::vector<std::string> seen_anchors;
  for (const auto& r : records) {
    if (const auto* t = std::get_if<uwb::TruthRecord>(&r)) truth[t->id].push_back(*t);
    if (const auto* g = std::get_if<uwb::RangeRecord>(&r)) {
      ranges.push_back(*g);
      tags.insert(g->tag);
      if (std::find(seen_anchors.begin(), seen_anchors.end(), g->anchor) == seen_anchors.end())
        seen_anchors.push_back(g->anchor);
    }
  }
  for (auto& [id, tr] : truth)
    std::sort(tr.begin(), tr.end(), [](const auto& x, const auto& y) { return x.t < y.t; });
  if (ranges.empty())
    throw uwb::io::InputError(a.records, 0, "", "no range records to calibrate from");
  std::string tag = a.tag;
  if (tag.empty()) {
    if (tags.size() != 1)
      throw std::invalid_argument("--tag: the records hold ranges of " +
                                  std::to_string(tags.size()) + " tags; name one");
    tag = *tags.begin();
  }
  if (!truth.count(tag))
    throw uwb::io::InputError(a.records, 0, "", "no truth records of tag '" + tag + "'");
  const std::vector<std::string> anchors = a.anchors.empty() ? seen_anchors : a.anchors;

  uwb::follow::CalibrationOptions co;
  co.bias_shape = a.affine ? uwb::follow::BiasShape::kAffine : uwb::follow::BiasShape::kConstant;
  co.trim_fraction_per_side = a.trim;
  uwb::io::CalibrationFile file;
  std::printf("calibrate %s: tag %s, %zu range records\n", a.records.c_str(), tag.c_str(),
              ranges.size());
  std::printf("  %-8s %8s %10s %10s %10s %9s %9s  %s\n", "anchor", "n", "bias [mm]", "u [mm]",
              "sigma [mm]", "rejected", "no truth", "status");
  bool all_ok = true;
  for (const std::string& id : anchors) {
    const auto tr = truth.find(id);
    if (tr == truth.end())
      throw uwb::io::InputError(a.records, 0, "", "no truth records of anchor '" + id + "'");
    const uwb::follow::RangeTruthSamples p =
        uwb::follow::pair_ranges_with_truth(ranges, tag, id, truth.at(tag), tr->second);
    const uwb::follow::AnchorCalibration c = uwb::follow::calibrate_anchor(p.range_m, p.truth_m, co);
    all_ok = all_ok && c.status == uwb::SolveStatus::kOk;
    std::printf("  %-8s %8d %10.1f %10.2f %10.1f %9d %9zu  %s\n", id.c_str(), c.n_samples,
                1e3 * c.bias0_m, 1e3 * c.bias0_u_m, 1e3 * c.sigma_m, c.n_rejected, p.no_truth,
                std::string(uwb::to_string(c.status)).c_str());
    file.ids.push_back(id);
    file.calibration.anchors.push_back(c);
  }
  std::FILE* f = std::fopen(a.out.c_str(), "w");
  if (!f) throw uwb::io::InputError(a.out, 0, "", "cannot open for writing").with_kind("io");
  const std::string json = uwb::io::to_json(file);
  const bool ok = std::fwrite(json.data(), 1, json.size(), f) == json.size();
  if (std::fclose(f) != 0 || !ok)
    throw uwb::io::InputError(a.out, 0, "", "cannot write").with_kind("io");
  std::printf("  wrote %s\n", a.out.c_str());
  return all_ok ? kExitOk : kExitFailure;
}

const Command kCalibrate{
    "calibrate",
    "Per-anchor range bias and sigma (thesis 3.1.2) from range and truth records -> JSON file",
    [](CLI::App& sub, int& exit_code) {
      auto a = std::make_shared<CalibrateArgs>();
      sub.add_option("records", a->records, "Records with range and truth (.jsonl or .csv)")
          ->required()->check(CLI::ExistingFile);
      sub.add_option("-o,--out", a->out, "Calibration file to write (JSON)")->required();
      sub.add_option("--tag", a->tag, "The tag ranged to (default: the records' only tag)");
      sub.add_option("--anchors", a->anchors,
                     "Anchor ids, in the order to write (default: order of first range)")
          ->delimiter(',');
      sub.add_flag("--affine", a->affine, "Fit beta(rho) = b0 + b1 rho (default: constant bias)");
      sub.add_option("--trim", a->trim, "Outlier fraction removed at each tail")
          ->capture_default_str();
      sub.add_flag("--lenient", a->lenient, "Skip bad record lines (counted) instead of failing");
      sub.callback([a, &exit_code] { exit_code = run_calibrate(*a); });
    }};

}  // namespace
}  // namespace uwbkit
