// `uwbkit demo`: the shipped example (data/examples: six anchors, one tag walking an ellipse,
// anchor A3 in NLoS for 3 s) located with Gauss-Newton and with the robust solver; prints every
// fix with its 1-sigma uncertainty and its error against the truth records, then a summary.
// The DTDoA system will take over this command when it lands (DESIGN.md, "The main job").
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "command.hpp"
#include "common.hpp"
#include "locate.hpp"
#include "uwb/io/site.hpp"

namespace uwbkit {
namespace {

struct DemoArgs {
  std::string example = std::string(UWB_SOURCE_DIR) + "/data/examples";
  std::string out = "uwbkit-demo";
  bool quiet = false;
};

const uwb::TruthRecord* nearest_truth(const std::vector<uwb::TruthRecord>& truth, const std::string& id,
                                      double t) {
  const uwb::TruthRecord* best = nullptr;
  for (const auto& x : truth)
    if (x.id == id && (!best || std::abs(x.t - t) < std::abs(best->t - t))) best = &x;
  return best && std::abs(best->t - t) < 0.05 ? best : nullptr;
}

int run_demo(const DemoArgs& a) {
  namespace fs = std::filesystem;
  const fs::path dir(a.example);
  const uwb::Site site = uwb::io::read_site(dir / "site.json");
  uwb::io::ReadReport report;
  std::vector<uwb::Record> records = read_records((dir / "ranges.jsonl").string(), false, report);
  uwb::io::check_anchors(records, site, (dir / "ranges.jsonl").string());
  std::vector<uwb::TruthRecord> truth;
  for (const auto& r : records)
    if (const auto* t = std::get_if<uwb::TruthRecord>(&r)) truth.push_back(*t);
  fs::create_directories(a.out);

  std::printf("uwbkit demo: %zu anchors, %s\n", site.anchors.size(), report.summary().c_str());
  int failures = 0;
  for (const std::string solver : {"gn", "robust"}) {
    LocateConfig cfg;
    cfg.solver = solver;
    cfg.sigma_m = 0.08;
    const LocateOutput res = locate(site, records, cfg);
    const std::string path = (fs::path(a.out) / ("positions_" + solver + ".csv")).string();
    RecordSink sink(path, "position");
    double sum2 = 0, worst = 0;
    std::size_t n = 0;
    if (!a.quiet) {
      std::printf("\n%s solver: fixes with 1-sigma uncertainty and error against truth\n", solver.c_str());
      std::printf("%7s %8s %8s %8s %8s %8s %8s %6s %8s  %s\n", "t [s]", "x [m]", "y [m]", "z [m]",
                  "sx [m]", "sy [m]", "sz [m]", "pdop", "err [m]", "status");
    }
    for (const auto& f : res.fixes) {
      sink.write(f);
      const uwb::TruthRecord* g = nearest_truth(truth, f.id, f.t);
      const double err = g ? std::sqrt(std::pow(f.x - g->x, 2) + std::pow(f.y - g->y, 2) + std::pow(f.z - g->z, 2)) : NAN;
      if (g && f.status == "ok") {
        sum2 += err * err;
        worst = std::max(worst, err);
        ++n;
      }
      if (!a.quiet)
        std::printf("%7.3f %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %6.2f %8.3f  %s\n", f.t, f.x, f.y, f.z,
                    std::sqrt(f.cov(0)), std::sqrt(f.cov(3)), std::sqrt(f.cov(5)), f.pdop.value_or(NAN), err,
                    f.status.c_str());
    }
    sink.close();
    const double rmse = n ? std::sqrt(sum2 / static_cast<double>(n)) : NAN;
    std::printf("%s: %zu fixes, %zu ok against truth, 3-D RMSE %.3f m, worst %.3f m -> %s\n", solver.c_str(),
                res.fixes.size(), n, rmse, worst, path.c_str());
    if (n == 0) ++failures;
  }
  std::printf("\nThe NLoS bias on A3 (t in [8, 11) s) pulls the Gauss-Newton fixes; the robust solver\n"
              "down-weights it. Try: uwbkit locate --site %s/site.json --in %s/ranges.jsonl --solver robust -o -\n",
              a.example.c_str(), a.example.c_str());
  return failures ? kExitFailure : kExitOk;
}

const Command kDemo{"demo", "Run the shipped example end to end and print fixes with their uncertainty",
                    [](CLI::App& sub, int& exit_code) {
                      auto a = std::make_shared<DemoArgs>();
                      sub.add_option("--example", a->example, "Folder with site.json and ranges.jsonl")
                          ->check(CLI::ExistingDirectory)->capture_default_str();
                      sub.add_option("-o,--out", a->out, "Output folder for the position CSVs")->capture_default_str();
                      sub.add_flag("-q,--quiet", a->quiet, "Only the summary lines");
                      sub.callback([a, &exit_code] { exit_code = run_demo(*a); });
                    }};

}  // namespace
}  // namespace uwbkit
