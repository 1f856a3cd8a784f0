// `uwbkit dop`: a planning map of dilution of precision and CRLB over a grid (thesis eq.
// (3.7)-(3.9)), as CSV and optionally as a PNG heat map drawn by gnuplot with the anchors on it.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "common.hpp"
#include "uwb/io/site.hpp"
#include "uwb/solve/dop.hpp"

namespace uwbkit {
namespace {

struct DopArgs {
  std::string site, area, out, plot, kind = "range", metric = "pdop";
  double step = 0.5, z = 1.0, sigma_m = 0.1;
  int dim = 2;
  std::optional<double> height;
};

std::array<double, 4> parse_area(const std::string& s) {
  std::array<double, 4> v{};
  std::stringstream in(s);
  std::string tok;
  for (int i = 0; i < 4; ++i) {
    if (!std::getline(in, tok, ','))
      throw std::invalid_argument("--area: expected XMIN,XMAX,YMIN,YMAX (got '" + s + "')");
    try {
      std::size_t used = 0;
      v[static_cast<std::size_t>(i)] = std::stod(tok, &used);
      if (used != tok.size()) throw std::invalid_argument(tok);
    } catch (const std::exception&) {
      throw std::invalid_argument("--area: '" + tok + "' is not a number");
    }
  }
  if (std::getline(in, tok)) throw std::invalid_argument("--area: expected exactly 4 numbers");
  if (!(v[0] < v[1]) || !(v[2] < v[3])) throw std::invalid_argument("--area: need XMIN < XMAX and YMIN < YMAX");
  return v;
}

void plot_png(const DopArgs& a, const uwb::Site& site, int column, const std::string& label) {
  const std::string script = a.plot + ".gp";
  {
    std::ofstream gp(script);
    gp << "set terminal png size 900,750\n"
       << "set output '" << a.plot << "'\n"
       << "set datafile separator ','\n"
       << "set title '" << label << " (" << a.kind << ", " << (a.height ? 2 : a.dim) << "-D unknowns, z = " << a.height.value_or(a.z) << " m)'\n"
       << "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset size ratio -1\n"
       << "set cblabel '" << label << "'\nset palette rgbformulae 33,13,10\n"
       << "set cbrange [0:*]\n"
       << "$anchors << EOD\n";
    for (const auto& an : site.anchors) gp << an.p_world.x() << "," << an.p_world.y() << "," << an.id << "\n";
    gp << "EOD\n"
       << "plot '" << a.out << "' skip 1 using 1:2:(column(" << column << ") > 0 ? column(" << column
       << ") : NaN) with image notitle, \\\n"
       << "  $anchors using 1:2 with points pt 7 ps 1.5 lc rgb 'black' title 'anchors', \\\n"
       << "  $anchors using 1:2:3 with labels offset 1,1 notitle\n";
  }
  try {
    run_gnuplot(script, "--plot");
  } catch (...) {
    std::remove(script.c_str());
    throw;
  }
  std::remove(script.c_str());
}

int run_dop(const DopArgs& a) {
  const uwb::Site site = uwb::io::read_site(a.site);
  const auto area = parse_area(a.area);
  if (!(a.step > 0)) throw std::invalid_argument("--step: must be > 0");
  const double cells = std::floor((area[1] - area[0]) / a.step + 1) * std::floor((area[3] - area[2]) / a.step + 1);
  if (cells > 2e7) throw std::invalid_argument("--step: grid of " + std::to_string(cells) + " cells is too large");

  std::vector<uwb::Vec3> anchors;
  std::vector<double> sigma;
  for (const auto& an : site.anchors) {
    anchors.push_back(an.p_world);
    sigma.push_back(an.sigma_m.value_or(a.sigma_m));
  }
  uwb::solve::Options o;
  o.dim = a.height ? 2 : a.dim;
  o.known_height_m = a.height;
  if (auto e = o.validate(); !e.empty()) throw std::invalid_argument("options: " + e);
  const auto kind = a.kind == "tdoa" ? uwb::solve::MapKind::kTdoa : uwb::solve::MapKind::kRange;
  const auto map = uwb::solve::dop_map(anchors, sigma, area[0], area[1], area[2], area[3], a.step,
                                       a.height.value_or(a.z), kind, o);

  std::ofstream out(a.out);
  if (!out) throw std::runtime_error(a.out + ": cannot open for writing");
  out << "x,y,hdop,vdop,pdop,gdop,crlb_rms_m,status\n" << std::setprecision(10);
  for (const auto& c : map) {
    const bool good = c.dop.status == uwb::SolveStatus::kOk;
    out << c.x << "," << c.y << ",";
    if (good)
      out << c.dop.hdop << "," << c.dop.vdop << "," << c.dop.pdop << "," << c.dop.gdop << "," << c.crlb_rms_m;
    else
      out << ",,,,";
    out << "," << uwb::to_string(c.dop.status) << "\n";
  }
  out.close();
  const uwb::solve::MapSummary sum = uwb::solve::summarize_map(map);
  std::cerr << "dop: " << sum.cells << " cells, " << sum.usable << " with usable geometry";
  if (sum.usable) std::cerr << ", PDoP from " << sum.pdop_min << " to " << sum.pdop_max;
  std::cerr << "\ndop: wrote " << a.out << "\n";
  if (!a.plot.empty()) {
    const int column = a.metric == "hdop" ? 3 : a.metric == "crlb" ? 7 : 5;
    plot_png(a, site, column, a.metric == "crlb" ? "CRLB rms [m]" : a.metric == "hdop" ? "HDoP" : "PDoP");
    std::cerr << "dop: wrote " << a.plot << "\n";
  }
  return kExitOk;
}

const Command kDop{
    "dop", "Map of PDoP/HDoP/CRLB over a grid for site planning (CSV, optional PNG)",
    [](CLI::App& sub, int& exit_code) {
      auto a = std::make_shared<DopArgs>();
      sub.add_option("--site", a->site, "Site file (JSON)")->required()->check(CLI::ExistingFile);
      sub.add_option("--area", a->area, "XMIN,XMAX,YMIN,YMAX [m]")->required();
      sub.add_option("--step", a->step, "Grid step [m]")->check(CLI::PositiveNumber)->capture_default_str();
      sub.add_option("--z", a->z, "Height of the map plane [m]")->capture_default_str();
      sub.add_option("--kind", a->kind, "range (TWR) or tdoa")->check(CLI::IsMember({"range", "tdoa"}))->capture_default_str();
      sub.add_option("--dim", a->dim, "2 (x, y unknown) or 3 (x, y, z unknown)")->check(CLI::IsMember({2, 3}))->capture_default_str();
      sub.add_option("--height", a->height, "Known tag height [m]: x, y unknown with 3-D ranges (overrides --z)");
      sub.add_option("--sigma", a->sigma_m, "Range sigma for the CRLB [m] (site sigma_m wins)")->check(CLI::PositiveNumber)->capture_default_str();
      sub.add_option("-o,--out", a->out, "Output map CSV")->required();
      sub.add_option("--plot", a->plot, "Also draw the map as a PNG (gnuplot)");
      sub.add_option("--metric", a->metric, "What --plot shows: pdop, hdop or crlb")
          ->check(CLI::IsMember({"pdop", "hdop", "crlb"}))->capture_default_str();
      sub.callback([a, &exit_code] { exit_code = run_dop(*a); });
    }};

}  // namespace
}  // namespace uwbkit
