// `uwbkit simulate SCENARIO.yaml -o DIR`: runs a scenario (docs/scenarios.md) and writes what
// the emulated devices emit - rx, twr, range, imu, cir - with the truth beside it:
//   DIR/records.jsonl (every record, JSON lines) or DIR/<type>.csv (one file per type),
//   DIR/site.json (the fixed anchors at t = 0, for `uwbkit locate --site`),
//   DIR/summary.json (what happened: frames, receptions, losses by cause, records).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "common.hpp"
#include "uwb/io/record_dir.hpp"
#include "uwb/io/scenario.hpp"
#include "uwb/sim/simulator.hpp"

namespace uwbkit {
namespace {

struct SimulateArgs {
  std::string scenario;
  std::string out;
  std::string format = "jsonl";
  std::optional<std::uint64_t> seed;
  bool quiet = false;
};

// site.json from uwb::sim::site_of (the fixed anchors at t = 0, the master and mounted ones
// marked), written with nlohmann's layout.
void write_site(const uwb::Site& site, const std::filesystem::path& path) {
  nlohmann::json anchors = nlohmann::json::array();
  for (const auto& an : site.anchors) {
    nlohmann::json a = {{"id", an.id}, {"x", an.p_world.x()}, {"y", an.p_world.y()}, {"z", an.p_world.z()}};
    if (an.role) a["role"] = *an.role;
    anchors.push_back(a);
  }
  std::ofstream f(path);
  f << nlohmann::json{{"anchors", anchors}}.dump(2) << "\n";
  if (!f) throw uwb::io::InputError(path.string(), 0, "", "cannot write");
}

int run_simulate(const SimulateArgs& a) {
  namespace fs = std::filesystem;
  const uwb::sim::Scenario s = uwb::io::read_scenario(a.scenario, a.seed);
  fs::create_directories(a.out);
  const fs::path dir(a.out);
  uwb::io::RecordDirWriter writer(dir, a.format == "csv", uwb::sim::payload_keys(s));
  uwb::sim::RecordSink sink(s, [&](const uwb::Record& r) { writer.write(r); });

  const std::size_t total_ms = static_cast<std::size_t>(s.duration_s * 1000);
  Progress progress("simulate", total_ms);
  const auto t0 = std::chrono::steady_clock::now();
  const uwb::sim::SimStats st = simulate_scenario(s, sink, a.seed, a.quiet ? nullptr : &progress, a.scenario);
  writer.close();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress.finish();
  write_site(uwb::sim::site_of(s), dir / "site.json");

  const std::uint64_t seed = a.seed.value_or(s.seed);
  nlohmann::json summary = {
      {"scenario", s.name}, {"seed", seed}, {"duration_s", s.duration_s},
      {"frames", st.frames}, {"receptions", st.receptions},
      {"lost", {{"channel", st.lost_channel}, {"range", st.lost_range},
                {"collision", st.lost_collision}, {"half_duplex", st.lost_half_duplex}}},
      {"twr_exchanges", st.twr_exchanges}, {"twr_failed", st.twr_failed},
      {"records", writer.count()}, {"wall_s", wall}};
  std::ofstream(dir / "summary.json") << summary.dump(2) << "\n";
  std::printf("simulate %s (seed %llu, %.3g s simulated): %llu frames, %llu receptions, lost %llu "
              "(channel %llu, range %llu, collision %llu, half-duplex %llu); %zu records -> %s "
              "in %.2f s\n",
              s.name.c_str(), static_cast<unsigned long long>(seed), s.duration_s,
              static_cast<unsigned long long>(st.frames),
              static_cast<unsigned long long>(st.receptions),
              static_cast<unsigned long long>(st.lost_channel + st.lost_range + st.lost_collision +
                                              st.lost_half_duplex),
              static_cast<unsigned long long>(st.lost_channel),
              static_cast<unsigned long long>(st.lost_range),
              static_cast<unsigned long long>(st.lost_collision),
              static_cast<unsigned long long>(st.lost_half_duplex), writer.count(),
              a.out.c_str(), wall);
  return kExitOk;
}

const Command kSimulate{
    "simulate", "Run a scenario (YAML) and write the records its devices would emit",
    [](CLI::App& sub, int& exit_code) {
      auto args = std::make_shared<SimulateArgs>();
      sub.add_option("scenario", args->scenario, "Scenario file (docs/scenarios.md)")
          ->required()
          ->check(CLI::ExistingFile);
      sub.add_option("-o,--out", args->out, "Output directory (created)")->required();
      sub.add_option("--format", args->format, "jsonl (records.jsonl) or csv (<type>.csv)")
          ->check(CLI::IsMember({"jsonl", "csv"}));
      sub.add_option("--seed", args->seed, "Seed (overrides the scenario's)");
      sub.add_flag("-q,--quiet", args->quiet, "No progress line");
      sub.callback([args, &exit_code] { exit_code = run_simulate(*args); });
    }};

}  // namespace
}  // namespace uwbkit
