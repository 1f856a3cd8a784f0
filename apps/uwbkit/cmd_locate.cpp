// `uwbkit locate`: positions from `range` or `tdoa` records and a site file, through
// uwb::solve::locate_records (solve/locator.hpp, which states the rules in full).
//
// Records are grouped into epochs per tag (solve/epochs.hpp: an epoch opens at the first
// unassigned record and holds one measurement per anchor, closed by a repeated anchor, a change
// of `seq`, half the tag's period or --window seconds; --repeats latest|all keep repeats in the
// window instead), each epoch is solved with the chosen solver, and one
// `position` record per epoch is written with its covariance, status, measurement count and
// PDoP. Per-measurement sigma: the record's sigma_m, else the anchor's sigma_m in the site file,
// else --sigma. A site anchor's bias_m is subtracted from its ranges. For tdoa epochs the noise
// model is per-anchor time-of-arrival noise (site sigma_m or --sigma) with the correlation of
// shared anchors; when every difference of an epoch carries its own sigma_m, those are used as
// independent variances instead (as a DTDoA tag reports them, thesis eq. (2.47)).
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "command.hpp"
#include "common.hpp"
#include "uwb/io/site.hpp"
#include "uwb/solve/locator.hpp"

namespace uwbkit {
namespace {

struct LocateArgs {
  std::string site, in, out;
  std::string solver = "gn";
  int dim = 3;
  std::optional<double> height;  ///< known tag height: dim 2 with z fixed
  double window_s = uwb::solve::EpochOptions{}.window_s;
  double sigma_m = uwb::model::RangeSigma{}.s0_m;  ///< default range / TOA sigma
  double consistency_probability = uwb::solve::LocatorOptions{}.consistency_probability;
  std::string repeats = "close";
  bool latest = false;
  bool lenient = false;
};

int run_locate(const LocateArgs& a) {
  if (a.latest && a.repeats == "all")
    throw std::invalid_argument("--latest-per-anchor: contradicts --repeats all");
  uwb::solve::LocatorOptions opts;
  opts.solver = *uwb::solve::parse_solver_kind(a.solver);  // CLI11 checked the name
  opts.solve.dim = a.height ? 2 : a.dim;
  opts.solve.known_height_m = a.height;
  opts.epochs.window_s = a.window_s;
  opts.epochs.repeats = a.latest || a.repeats == "latest" ? uwb::solve::Repeats::kLatest
                        : a.repeats == "all"              ? uwb::solve::Repeats::kAll
                                                          : uwb::solve::Repeats::kClose;
  opts.range_model.sigma.s0_m = a.sigma_m;
  opts.consistency_probability = a.consistency_probability;
  const uwb::Site site = uwb::io::read_site(a.site);
  uwb::io::ReadReport report;
  std::vector<uwb::Record> records = read_records(a.in, a.lenient, report);
  uwb::io::check_anchors(records, site, a.in, {.lenient = a.lenient}, &report);
  if (auto e = opts.solve.validate(); !e.empty()) throw std::invalid_argument("solver options: " + e);
  Progress progress("locate", records.size());
  const uwb::solve::LocateResult res =
      uwb::solve::locate_records(site, records, opts, [&progress](std::size_t done, std::size_t total) {
        progress.set_total(total);
        progress.update(done);
      });
  progress.finish();
  if (res.fixes.empty())
    throw uwb::io::InputError(a.in, 0, "type", "no range or tdoa records to locate from");
  const uwb::solve::LocatorCounters& n = res.counters;

  RecordSink sink(a.out, "position");
  for (const auto& f : res.fixes) sink.write(f);
  sink.close();

  std::ostringstream msg;
  msg << "locate: " << report.summary() << "\n";
  msg << "locate: " << res.fixes.size() << " fixes (" << n.range_epochs << " range epochs, "
      << n.diff_epochs << " tdoa epochs), solver " << uwb::solve::solver_name(opts.solver) << ", dim "
      << opts.solve.dim;
  if (a.height) msg << " at z = " << *a.height << " m";
  msg << ":";
  for (const auto& [s, k] : n.by_status) msg << " " << k << " " << s;
  msg << "\n";
  if (const auto it = n.by_status.find("inconsistent");
      it != n.by_status.end() && it->second * 20 > res.fixes.size())
    msg << "locate: " << it->second << " of " << res.fixes.size()
        << " fixes are inconsistent (their residuals exceed the noise model): if that is most "
           "of them, --sigma or the site's sigma_m is smaller than the ranges' real error\n";
  for (const auto& [type, k] : n.ignored)
    msg << "locate: ignored " << k << " " << type << " records (not range/tdoa)\n";
  if (a.out != "-") msg << "locate: wrote " << a.out << "\n";
  std::cerr << msg.str();
  return kExitOk;
}

const Command kLocate{
    "locate", "Positions from range or tdoa records: one position record per tag epoch",
    [](CLI::App& sub, int& exit_code) {
      auto a = std::make_shared<LocateArgs>();
      sub.add_option("--site", a->site, "Site file (JSON) naming the anchors")->required()->check(CLI::ExistingFile);
      sub.add_option("--in", a->in, "Records (.jsonl or .csv) holding range and/or tdoa records")
          ->required()->check(CLI::ExistingFile);
      sub.add_option("-o,--out", a->out, "Output positions: .csv, .jsonl, or - for JSON lines on stdout")->required();
      sub.add_option("--solver", a->solver, "lls | wls | gn | lm | robust")
          ->check(CLI::IsMember(std::vector<std::string>(uwb::solve::kSolverKindNames.begin(),
                                                         uwb::solve::kSolverKindNames.end())))->capture_default_str();
      sub.add_option("--dim", a->dim, "2 or 3 (2: planar, anchor z ignored, unless --height)")
          ->check(CLI::IsMember({2, 3}))->capture_default_str();
      sub.add_option("--height", a->height, "Known tag height [m]: solve x, y with z fixed (implies --dim 2)");
      sub.add_option("--window", a->window_s, "Epoch window [s] per tag")->check(CLI::PositiveNumber)->capture_default_str();
      sub.add_option("--sigma", a->sigma_m, "Default range / time-of-arrival sigma [m]")
          ->check(CLI::PositiveNumber)->capture_default_str();
      sub.add_option("--repeats", a->repeats,
                     "A second measurement of an anchor (pair) in an epoch: close (it starts the next epoch), "
                     "latest (it replaces the first), all (both kept, averaged by the solver)")
          ->check(CLI::IsMember({"close", "latest", "all"}))->capture_default_str();
      sub.add_flag("--latest-per-anchor", a->latest, "Same as --repeats latest");
      sub.add_option("--consistency-probability", a->consistency_probability,
                     "wls/gn/lm: a fix whose residual chi-square is above this quantile is written "
                     "'inconsistent' (1: no test)")
          ->check(CLI::Range(0.5, 1.0))->capture_default_str();
      sub.add_flag("--lenient", a->lenient, "Skip bad input lines (counted and reported) instead of stopping");
      sub.callback([a, &exit_code] { exit_code = run_locate(*a); });
    }};

}  // namespace
}  // namespace uwbkit
