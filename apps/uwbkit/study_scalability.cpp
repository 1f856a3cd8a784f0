// `uwbkit study scalability` (thesis 2.5, the DTDoA issue): per-tag update rate and channel
// occupancy against the number of tags N = 1 ... 10^6 for DTDoA, UTDoA (pure ALOHA) and TWR on
// the thesis lab. The table is uwb::sim::scalability_study (include/uwb/sim/scalability.hpp;
// the laws and counters are in uwb/sim/capacity.hpp); this face parses the options, prints the
// table, writes scalability.csv and plots scalability.png with gnuplot.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "command.hpp"
#include "study.hpp"
#include "uwb/sim/airtime.hpp"
#include "uwb/sim/scalability.hpp"

namespace uwbkit {
namespace {

namespace sim = uwb::sim;
using sim::AccessScheme;

struct Args {
  std::string out = "scalability";
  int max_sim_tags = 10000;
  std::uint64_t seed = 1;
  bool quiet = false;
  double blink_rate_hz = 10;
  std::string data_rate = "6.8M";
  int prf_mhz = 64;
  int preamble = 128;
};

// ---- output ------------------------------------------------------------------------------

std::string num(double v, int prec = 6) {
  if (std::isnan(v)) return "";
  std::ostringstream o;
  o << std::setprecision(prec) << v;
  return o.str();
}

void write_csv(const std::filesystem::path& path, const std::vector<sim::ScalabilityRow>& pts) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path.string() + ": cannot open for writing");
  f << "n_tags,scheme,simulated,sim_duration_s,measured_rate_hz,measured_min_tag_rate_hz,"
       "measured_rate_all_anchors_hz,measured_rate_nocapture_hz,analytic_rate_hz,"
       "measured_occupancy,analytic_occupancy,frames,lost_collision\n";
  for (const sim::ScalabilityRow& p : pts) {
    f << num(p.n_tags, 8) << ',' << sim::to_string(p.scheme) << ',' << (p.simulated ? 1 : 0) << ','
      << (p.simulated ? num(p.duration_s) : "") << ',' << num(p.rate_hz) << ','
      << num(p.min_tag_rate_hz) << ',' << num(p.rate_all_hz) << ',' << num(p.rate_nocapture_hz)
      << ',' << num(p.analytic_rate_hz) << ',' << num(p.occupancy) << ','
      << num(p.analytic_occupancy) << ','
      << (p.simulated ? std::to_string(p.frames) : "") << ','
      << (p.simulated ? std::to_string(p.collisions) : "") << '\n';
  }
  if (!f) throw std::runtime_error(path.string() + ": write failed");
}

void run_gnuplot(const std::filesystem::path& script) {
  const std::string cmd = "gnuplot '" + script.string() + "' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) throw std::runtime_error("scalability.png: cannot run gnuplot");
  std::string output;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p)) output += buf;
  const int rc = pclose(p);
  if (rc != 0)
    throw std::runtime_error("scalability.png: gnuplot failed (install Debian package gnuplot-nox): " + output);
}

void write_png(const std::filesystem::path& dir, const sim::CapacitySetup& su,
               const sim::Saturation& sat, double max_tags) {
  const auto csv = (dir / "scalability.csv").string();
  const auto png = (dir / "scalability.png").string();
  const auto script = dir / "scalability.gp";
  {
    std::ofstream gp(script);
    gp << std::setprecision(10)
       << "set terminal png size 1000,1150 enhanced\n"
       << "set output '" << png << "'\n"
       << "set datafile separator ','\n"
       << "r = " << su.blink_rate_hz << "; Tb = " << su.blink_air_s << "; Tc = " << su.dtdoa_cycle_s
       << "; A = " << su.receivers << "; Ts = " << su.twr.slot_s << "\n"
       << "occ_d = " << sim::analytic_occupancy(su, AccessScheme::kDtdoa, 1)
       << "; occ_t = " << sim::analytic_occupancy(su, AccessScheme::kTwr, 1) << "\n"
       << "dt(x) = 1 / Tc\nut(x) = r * exp(-2 * (x - 1) * r * Tb)\ntw(x) = 1 / (x * A * Ts)\n"
       << "sim(s, c) = (strcol(2) eq s && column(3) == 1 && column(c) > 0) ? column(c) : NaN\n"
       << "f = '" << csv << "'\n"
       << "set logscale xy\nset xrange [1:" << max_tags << "]\nset samples 600\n"
       << "set format x '10^{%L}'\nset format y '10^{%L}'\nset grid\n"
       << "set key top right box opaque font ',10'\n"
       << "set multiplot layout 2,1 title 'uwbkit study scalability: thesis lab (master + 5 anchors), "
       << sim::to_string(su.phy.data_rate) << ", PRF " << (su.phy.prf == sim::Prf::k64MHz ? 64 : 16)
       << " MHz, preamble " << su.phy.preamble_symbols << "' font ',12'\n"
       << "set title 'Per-tag update rate'\nset ylabel 'update rate per tag [Hz]'\n"
       << "set xlabel 'number of tags N'\nset yrange [1e-4:500]\n"
       << "set key bottom left box opaque\n"
       << "set arrow 1 from " << sat.utdoa_half_n << ",1e-4 to " << sat.utdoa_half_n
       << ",500 nohead lw 1 lc rgb 'blue'\n"
       << "set label 1 sprintf(\"UTDoA useful rate < r/2\\nfrom N = %.0f\", " << sat.utdoa_half_n
       << ") at " << sat.utdoa_half_n * 1.2 << ",3e-2 left tc rgb 'blue' font ',10'\n"
       << "set arrow 2 from " << sat.twr_1hz_n << ",1e-4 to " << sat.twr_1hz_n
       << ",500 nohead lw 1 lc rgb 'red'\n"
       << "set label 2 sprintf(\"TWR < 1 Hz\\nfrom N = %.0f\", " << sat.twr_1hz_n << ") at "
       << sat.twr_1hz_n / 1.2 << ",3e-2 right tc rgb 'red' font ',10'\n"
       << "plot dt(x) w l lw 2 lc rgb 'dark-green' t 'DTDoA analytic 1/T_{cycle}', \\\n"
       << "  f u 1:(sim('dtdoa', 5)) w p pt 7 ps 1.4 lc rgb 'dark-green' t 'DTDoA simulated', \\\n"
       << "  ut(x) w l lw 2 lc rgb 'blue' t 'UTDoA analytic r e^{-2(N-1) r T_{blink}}', \\\n"
       << "  f u 1:(sim('utdoa', 5)) w p pt 7 ps 1.4 lc rgb 'blue' t 'UTDoA simulated (>= 4 anchors, capture 6 dB)', \\\n"
       << "  f u 1:(sim('utdoa', 8)) w p pt 6 ps 1.8 lc rgb 'blue' t 'UTDoA simulated, no capture', \\\n"
       << "  tw(x) w l lw 2 lc rgb 'red' t 'TWR analytic 1/(N A T_{slot})', \\\n"
       << "  f u 1:(sim('twr', 5)) w p pt 5 ps 1.2 lc rgb 'red' t 'TWR simulated'\n"
       << "unset arrow\nunset label\n"
       << "set title 'Channel occupancy'\nset ylabel 'airtime per second'\nset yrange [1e-3:2e3]\n"
       << "set arrow 3 from 1,1 to " << max_tags << ",1 nohead dt 3 lc rgb 'black'\n"
       << "set key top left\n"
       << "plot occ_d w l lw 2 lc rgb 'dark-green' t 'DTDoA (independent of N)', \\\n"
       << "  f u 1:(sim('dtdoa', 10)) w p pt 7 ps 1.4 lc rgb 'dark-green' t 'DTDoA simulated', \\\n"
       << "  x * r * Tb w l lw 2 lc rgb 'blue' t 'UTDoA offered load G = N r T_{blink}', \\\n"
       << "  f u 1:(sim('utdoa', 10)) w p pt 7 ps 1.4 lc rgb 'blue' t 'UTDoA simulated', \\\n"
       << "  occ_t w l lw 2 lc rgb 'red' t 'TWR (independent of N)', \\\n"
       << "  f u 1:(sim('twr', 10)) w p pt 5 ps 1.2 lc rgb 'red' t 'TWR simulated'\n"
       << "unset multiplot\n";
  }
  run_gnuplot(script);
  std::filesystem::remove(script);
}

int run(const Args& a) {
  if (!(a.blink_rate_hz > 0)) throw std::invalid_argument("--blink-rate: must be > 0");
  sim::ScalabilityOptions o;
  o.phy.data_rate = sim::parse_data_rate(a.data_rate);
  o.phy.prf = sim::parse_prf(a.prf_mhz);
  o.phy.preamble_symbols = a.preamble;
  sim::validate(o.phy);
  o.blink_rate_hz = a.blink_rate_hz;
  o.max_sim_tags = a.max_sim_tags;
  o.seed = a.seed;
  const sim::CapacitySetup su = sim::make_capacity_setup(o);
  const int n_rx = su.receivers;
  const auto t0 = std::chrono::steady_clock::now();
  std::printf("scalability: seed %llu; PHY %s, PRF %d MHz, preamble %d; thesis lab, master + %d "
              "anchors, ideal channel (capture 6 dB)\n",
              static_cast<unsigned long long>(a.seed), sim::to_string(su.phy.data_rate).c_str(),
              a.prf_mhz, a.preamble, n_rx - 1);
  std::printf("  DTDoA: %d-byte frames %.1f us, slot %.2f ms, cycle %.2f ms\n", su.dtdoa.frame_bytes,
              su.dtdoa_air_s * 1e6, su.dtdoa.slot_s * 1e3, su.dtdoa_cycle_s * 1e3);
  std::printf("  UTDoA: %d-byte blinks %.1f us, Poisson at %g Hz per tag; useful = heard by >= %d "
              "of %d anchors\n",
              su.utdoa.blink_bytes, su.blink_air_s * 1e6, su.blink_rate_hz, sim::kMinReceiversFix3d, n_rx);
  std::printf("  TWR:   DS-TWR, poll/response/final %.1f/%.1f/%.1f us, reply %.0f us, slot %.0f us, "
              "%d anchors per tag\n",
              su.poll_air_s * 1e6, su.resp_air_s * 1e6, su.final_air_s * 1e6, su.twr.reply_s * 1e6,
              su.twr.slot_s * 1e6, n_rx);
  std::fflush(stdout);

  auto ts = std::chrono::steady_clock::now();
  const sim::ScalabilityTable table = sim::scalability_study(
      o, [&](const sim::ScalabilityRow& p, std::size_t done, std::size_t total) {
        const auto now = std::chrono::steady_clock::now();
        if (!a.quiet)
          std::fprintf(stderr, "scalability: simulated %zu/%zu  %-5s N = %-6g %8.3g s simulated, "
                               "%9llu frames, %.2f s\n",
                       done, total, sim::to_string(p.scheme), p.n_tags, p.duration_s,
                       static_cast<unsigned long long>(p.frames),
                       std::chrono::duration<double>(now - ts).count());
        ts = now;
      });
  const std::vector<sim::ScalabilityRow>& pts = table.rows;

  std::printf("\n%8s  %-5s  %12s  %12s  %12s  %10s  %10s\n", "N", "scheme", "measured_Hz",
              "no_capt_Hz", "analytic_Hz", "occupancy", "meas_occ");
  for (const sim::ScalabilityRow& p : pts) {
    const auto cell = [](double v) { return std::isnan(v) ? std::string("-") : num(v, 5); };
    std::printf("%8g  %-5s  %12s  %12s  %12s  %10s  %10s\n", p.n_tags, sim::to_string(p.scheme),
                cell(p.rate_hz).c_str(), cell(p.rate_nocapture_hz).c_str(),
                num(p.analytic_rate_hz, 5).c_str(), num(p.analytic_occupancy, 4).c_str(),
                cell(p.occupancy).c_str());
  }

  const sim::Saturation& sat = table.saturation;
  std::printf("\nwhere each scheme saturates (analytic; simulated up to N = %d):\n", a.max_sim_tags);
  std::printf("  DTDoA: %.4g Hz per tag and occupancy %.3f at every N: tags never transmit\n",
              1 / su.dtdoa_cycle_s, sim::analytic_occupancy(su, AccessScheme::kDtdoa, 1));
  std::printf("  UTDoA: useful rate < r/2 from N = %.0f (G = ln2/2), aggregate throughput peaks at "
              "N = %.0f (G = 0.5, %.0f fixes/s), G = 1 at N = %.0f\n",
              sat.utdoa_half_n, sat.utdoa_peak_n, sat.utdoa_peak_n * a.blink_rate_hz * std::exp(-1.0),
              sat.utdoa_full_n);
  std::printf("  TWR:   below DTDoA's rate from N = %.2f, below %g Hz from N = %.1f, below 1 Hz from "
              "N = %.0f\n",
              sat.twr_dtdoa_n, a.blink_rate_hz, sat.twr_blink_n, sat.twr_1hz_n);

  const std::filesystem::path dir(a.out);
  std::filesystem::create_directories(dir);
  write_csv(dir / "scalability.csv", pts);
  write_png(dir, su, sat, o.max_tags);
  std::printf("\nwrote %s and %s (%.1f s)\n", (dir / "scalability.csv").string().c_str(),
              (dir / "scalability.png").string().c_str(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return kExitOk;
}

const Study kScalability{
    "scalability",
    "Per-tag update rate and channel occupancy vs number of tags: DTDoA, UTDoA (ALOHA), TWR",
    [](CLI::App& sub, int& exit_code) {
      auto a = std::make_shared<Args>();
      sub.add_option("-o,--out", a->out, "Output directory (scalability.csv, scalability.png)")
          ->capture_default_str();
      sub.add_option("--max-sim-tags", a->max_sim_tags,
                     "Simulate N = 1, 3, 10, ... up to this many tags (analytic beyond, to 10^6)")
          ->check(CLI::Range(1, 1000000))->capture_default_str();
      sub.add_option("--seed", a->seed, "Seed of the tag positions and of every run")->capture_default_str();
      sub.add_option("--blink-rate", a->blink_rate_hz, "UTDoA blink rate per tag [Hz]")
          ->check(CLI::PositiveNumber)->capture_default_str();
      sub.add_option("--data-rate", a->data_rate, "PHY data rate: 110k, 850k or 6.8M")
          ->check(CLI::IsMember({"110k", "850k", "6.8M"}))->capture_default_str();
      sub.add_option("--prf", a->prf_mhz, "PRF [MHz]: 16 or 64")->check(CLI::IsMember({16, 64}))->capture_default_str();
      sub.add_option("--preamble", a->preamble, "Preamble symbols")
          ->check(CLI::IsMember({64, 128, 256, 512, 1024, 1536, 2048, 4096}))->capture_default_str();
      sub.add_flag("-q,--quiet", a->quiet, "No progress lines");
      sub.callback([a, &exit_code] { exit_code = run(*a); });
    }};

}  // namespace
}  // namespace uwbkit
