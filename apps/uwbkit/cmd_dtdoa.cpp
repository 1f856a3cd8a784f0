// `uwbkit dtdoa`: the DTDoA tag pipeline (thesis 2.5, include/uwb/sync/dtdoa.hpp) over a file
// of `rx` records - what listening tags heard - and a site file naming the anchors (the master
// with "role": "master"). Writes one `position` record per tag and cycle, and optionally the
// `tdoa` differences, then prints what was detected along the way (duplicates, stale frames,
// clock resets, cycles without the master, rejected fixes).
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "common.hpp"
#include "uwb/io/site.hpp"
#include "uwb/sync/dtdoa.hpp"

namespace uwbkit {
namespace {

struct DtdoaArgs {
  std::string site, in, out, tdoa_out;
  uwb::sync::DtdoaOptions opts;
  std::optional<double> height;
  bool lenient = false;
};

void print_counters(const uwb::sync::DtdoaCounters& c, std::ostream& os) {
  os << "dtdoa: " << c.frames << " frames, " << c.cycles << " cycles, " << c.differences
     << " differences, " << c.fixes << " fixes; detected: " << c.duplicates << " duplicate, "
     << c.stale << " stale, " << c.unknown_sender << " unknown-sender frames, " << c.clock_resets
     << " clock resets, " << c.no_master << " cycles without the master, " << c.no_sync
     << " frames before their clock fit, " << c.too_few << " cycles with too few differences, "
     << c.rejected_fixes << " rejected fixes, " << c.cold_starts
     << " fixes recovered by a closed-form restart, " << c.inconsistent
     << " fixes flagged inconsistent (written with that status)";
  if (c.track_gated || c.track_reopened || c.track_restarts)
    os << "; tracking filter: " << c.track_gated << " fixes gated, " << c.track_reopened << " re-opens, "
       << c.track_restarts << " restarts";
  os << "\n";
}

int run_dtdoa(DtdoaArgs a) {
  const uwb::Site site = uwb::io::read_site(a.site);
  if (a.height) {
    a.opts.solver.dim = 2;
    a.opts.solver.known_height_m = a.height;
  }
  try {
    uwb::sync::validate(a.opts, site);
  } catch (const std::invalid_argument& e) {
    throw uwb::io::InputError(a.site, 0, "", e.what());
  }
  a.opts.emit_tdoa = !a.tdoa_out.empty();
  uwb::io::ReadReport report;
  const std::vector<uwb::Record> records = read_records(a.in, a.lenient, report);
  uwb::sync::DtdoaEngine engine(site, a.opts);
  Progress progress("dtdoa", records.size());
  std::vector<uwb::Record> out;
  std::size_t rx = 0;
  for (std::size_t i = 0; i < records.size(); ++i) {
    rx += std::holds_alternative<uwb::RxRecord>(records[i]);
    engine.push(records[i], out);
    if ((i & 0xFFF) == 0) progress.update(i);
  }
  engine.flush(out);
  progress.finish();
  if (rx == 0) throw uwb::io::InputError(a.in, 0, "type", "no rx records (what DTDoA tags hear)");
  RecordSink pos(a.out, "position");
  std::unique_ptr<RecordSink> td = a.tdoa_out.empty() ? nullptr : std::make_unique<RecordSink>(a.tdoa_out, "tdoa");
  for (const auto& r : out) {
    if (std::holds_alternative<uwb::PositionRecord>(r)) pos.write(r);
    else if (td) td->write(r);
  }
  pos.close();
  if (td) td->close();
  std::ostringstream msg;
  msg << "dtdoa: " << report.summary() << "\n";
  msg << "dtdoa: " << engine.tag_count() << " tags\n";
  print_counters(engine.totals(), msg);
  std::cerr << msg.str();
  return kExitOk;
}

const Command kDtdoa{
    "dtdoa", "DTDoA tag pipeline (thesis 2.5): positions from the rx records listening tags heard",
    [](CLI::App& sub, int& exit_code) {
      auto a = std::make_shared<DtdoaArgs>();
      sub.add_option("--site", a->site, "Site file (JSON); the master has \"role\": \"master\"")
          ->required()
          ->check(CLI::ExistingFile);
      sub.add_option("--in", a->in, "rx records (.jsonl or .csv), e.g. from uwbkit simulate")
          ->required()
          ->check(CLI::ExistingFile);
      sub.add_option("-o,--out", a->out, "Output positions: .csv, .jsonl, or - for stdout")->required();
      sub.add_option("--tdoa", a->tdoa_out, "Also write the tdoa differences here (.csv/.jsonl)");
      sub.add_option("--master", a->opts.master, "Master anchor id (default: the site's role master)");
      sub.add_option("--sigma", a->opts.sigma_m,
                     "Sigma of one frame's arrival [m] until the clock fits measure it (docs/dtdoa.md)")
          ->check(CLI::PositiveNumber)->capture_default_str();
      sub.add_flag_function("--fixed-sigma", [a](std::int64_t) { a->opts.measured_sigma = false; },
                   "Keep --sigma; do not take it from the clock fits' residuals");
      sub.add_option("--sync-bias-sigma", a->opts.sigma_sync_bias_m,
                     "Sigma of the anchors' common sync bias [m] (0: calibrated antenna delays)")
          ->check(CLI::NonNegativeNumber)->capture_default_str();
      sub.add_option("--bias-per-m", a->opts.sigma_bias_per_m,
                     "Sigma of the channel's range-dependent bias per metre of a reception (0: none)")
          ->check(CLI::NonNegativeNumber)->capture_default_str();
      sub.add_option("--consistency-alpha", a->opts.consistency_alpha,
                     "False-alarm rate of the residual chi-square test that flags a fix inconsistent (0: off)")
          ->check(CLI::Range(0.0, 0.5))->capture_default_str();
      sub.add_option("--dim", a->opts.solver.dim, "2 or 3")->check(CLI::IsMember({2, 3}));
      sub.add_option("--height", a->height, "Known tag height [m] (solve x, y; implies --dim 2)");
      sub.add_option("--sync-window", a->opts.anchor_sync.window_s,
                     "Clock-fit window [s] (0: the thesis's two messages)")
          ->check(CLI::NonNegativeNumber)
          ->each([a](const std::string&) { a->opts.tag_sync.window_s = a->opts.anchor_sync.window_s; });
      sub.add_option("--bits", a->opts.anchor_sync.bits, "Stamp width on air: 40 or 32")
          ->check(CLI::IsMember({32, 40}))
          ->each([a](const std::string&) { a->opts.tag_sync.bits = a->opts.anchor_sync.bits; });
      sub.add_flag("--track", a->opts.track.enabled,
                   "Write the constant-velocity tracking filter's estimate at each fix (docs/dtdoa.md)");
      sub.add_option("--track-q", a->opts.track.q_m2ps3, "Tracking filter acceleration density [m^2/s^3]")
          ->check(CLI::NonNegativeNumber)
          ->capture_default_str();
      sub.add_flag("--lenient", a->lenient, "Skip bad input lines (counted) instead of stopping");
      sub.callback([a, &exit_code] { exit_code = run_dtdoa(*a); });
    }};

}  // namespace
}  // namespace uwbkit
