// Reader for the Hanyang outdoor UWB dataset and its evaluation-window rule (hanyang.hpp).
// Each file is read line by line; a row is split on commas and every cell the reader uses is
// parsed strictly (the whole cell must be a finite number), so a corrupt cell is reported with
// its file, 1-based line and column name instead of being half-read. The power readings
// (field.rssi, field.rssi_fp, RSSI(dBm), RSSI_fp(dBm)) and the truth heading are optional: the
// DWM1001 logs -inf / nan / nothing when a frame's power register reads zero, and no pipeline
// needs them, so such a cell is read as missing and counted (csv_table.hpp, opt_number).
#include "uwb/io/hanyang.hpp"

#include "csv_table.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string_view>
#include <tuple>

namespace uwb::io::hanyang {
namespace {

constexpr double kNsToS = 1e-9;
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr double kCmToM = 0.01;

using detail::split;
using detail::trim;
using Table = detail::CsvTable;

}  // namespace

AnchorRanges read_anchor_file(const std::filesystem::path& path, const ReadOptions& opts,
                              ReadReport* report) {
  Table tab(path, opts, report);
  if (!tab.read_header()) throw InputError(tab.name(), 0, "", "empty file");
  const std::size_t c_stamp = tab.column("field.stamp"), c_id = tab.column("field.id"),
                    c_x = tab.column("field.x"), c_y = tab.column("field.y"),
                    c_z = tab.column("field.z"), c_r = tab.column("field.distanceFromTag"),
                    c_rssi = tab.column("field.rssi"), c_fp = tab.column("field.rssi_fp");
  AnchorRanges out;
  bool have_anchor = false;
  while (tab.next_row()) {
    try {
      const double stamp_ns = tab.number(c_stamp, "field.stamp");
      const double id = tab.number(c_id, "field.id");
      const Vec3 p(tab.number(c_x, "field.x"), tab.number(c_y, "field.y"),
                   tab.number(c_z, "field.z"));
      const double r = tab.number(c_r, "field.distanceFromTag");
      if (r < 0)
        throw InputError(tab.name(), tab.line_no(), "field.distanceFromTag", "must be >= 0")
            .with_kind("out-of-range");
      const std::string anchor_id = "A" + std::string(tab.cell(c_id));
      if (!have_anchor) {
        if (id != std::floor(id) || id < 0)
          throw InputError(tab.name(), tab.line_no(), "field.id", "must be a non-negative integer");
        out.anchor.id = anchor_id;
        out.anchor.p_world = p;
        have_anchor = true;
      } else if (anchor_id != out.anchor.id) {
        throw InputError(tab.name(), tab.line_no(), "field.id",
                         "must be the same anchor in the whole file (" + out.anchor.id + ")")
            .with_kind("unknown-anchor");
      } else if (p != out.anchor.p_world) {
        throw InputError(tab.name(), tab.line_no(), "field.x",
                         "anchor position must be constant within a file")
            .with_kind("out-of-range");
      }
      RangeRecord rec;
      rec.t = stamp_ns * kNsToS;
      rec.tag = kTagId;
      rec.anchor = anchor_id;
      rec.range_m = r;
      rec.rssi_dbm = tab.opt_number(c_rssi, "field.rssi");
      rec.fp_dbm = tab.opt_number(c_fp, "field.rssi_fp");
      out.ranges.push_back(std::move(rec));
      tab.kept();
    } catch (const InputError& e) {
      tab.fail(e);
    }
  }
  if (!have_anchor) throw InputError(tab.name(), 0, "", "no data rows");
  return out;
}

std::vector<TruthRecord> read_trajectory(const std::filesystem::path& path,
                                         const ReadOptions& opts, ReadReport* report) {
  Table tab(path, opts, report);
  if (!tab.read_header()) throw InputError(tab.name(), 0, "", "empty file");
  const std::size_t c_t = tab.column("timestamp"), c_x = tab.column("x"), c_y = tab.column("y"),
                    c_z = tab.column("z"), c_h = tab.column("heading_degrees");
  std::vector<TruthRecord> out;
  while (tab.next_row()) {
    try {
      TruthRecord rec;
      rec.t = tab.number(c_t, "timestamp") * kNsToS;
      rec.id = kTagId;
      rec.x = tab.number(c_x, "x");
      rec.y = tab.number(c_y, "y");
      rec.z = tab.number(c_z, "z");
      if (const auto h = tab.opt_number(c_h, "heading_degrees")) rec.yaw_rad = *h * kDegToRad;
      if (!out.empty() && rec.t < out.back().t)
        throw InputError(tab.name(), tab.line_no(), "timestamp", "must not decrease")
            .with_kind("out-of-range");
      out.push_back(std::move(rec));
      tab.kept();
    } catch (const InputError& e) {
      tab.fail(e);
    }
  }
  return out;
}

std::vector<PositionRecord> read_estimates(const std::filesystem::path& path,
                                           const ReadOptions& opts, ReadReport* report) {
  Table tab(path, opts, report);
  if (!tab.read_header()) throw InputError(tab.name(), 0, "", "empty file");
  const std::size_t c_t = tab.column("timestamp"), c_x = tab.column("x"), c_y = tab.column("y"),
                    c_z = tab.column("z");
  std::vector<PositionRecord> out;
  while (tab.next_row()) {
    try {
      PositionRecord rec;
      rec.t = tab.number(c_t, "timestamp") * kNsToS;
      rec.id = kTagId;
      rec.x = tab.number(c_x, "x");
      rec.y = tab.number(c_y, "y");
      rec.z = tab.number(c_z, "z");
      out.push_back(std::move(rec));
      tab.kept();
    } catch (const InputError& e) {
      tab.fail(e);
    }
  }
  return out;
}

DynamicCase read_dynamic_case(const std::filesystem::path& dir, std::optional<Trajectory> trajectory,
                              const ReadOptions& opts, ReadReport* report) {
  namespace fs = std::filesystem;
  DynamicCase c;
  c.dir = dir;
  if (trajectory) {
    c.trajectory = *trajectory;
  } else {
    const std::string parent = fs::absolute(dir).lexically_normal().parent_path().filename().string();
    const std::string parent2 =
        fs::absolute(dir).lexically_normal().parent_path().parent_path().filename().string();
    // "dir/" normalises to an empty filename; look one level up in that case.
    const std::string p = parent.rfind("Trajectory_", 0) == 0 ? parent : parent2;
    if (p == "Trajectory_A") c.trajectory = Trajectory::kA;
    else if (p == "Trajectory_B") c.trajectory = Trajectory::kB;
    else
      throw InputError(dir.string(), 0, "",
                       "cannot tell the trajectory (parent folder must be Trajectory_A or "
                       "Trajectory_B, or give it explicitly)");
  }
  for (const char* f : kAnchorFiles) {
    const fs::path p = dir / f;
    if (!fs::exists(p)) throw InputError(p.string(), 0, "", "missing anchor file");
    AnchorRanges a = read_anchor_file(p, opts, report);
    if (c.site.find(a.anchor.id) >= 0)
      throw InputError(p.string(), 0, "field.id", "anchor " + a.anchor.id + " appears twice");
    c.site.anchors.push_back(a.anchor);
    c.ranges.insert(c.ranges.end(), a.ranges.begin(), a.ranges.end());
  }
  std::stable_sort(c.ranges.begin(), c.ranges.end(),
                   [](const RangeRecord& a, const RangeRecord& b) { return a.t < b.t; });
  const fs::path tp = dir / "trajectory.csv";
  if (!fs::exists(tp)) throw InputError(tp.string(), 0, "", "missing truth file");
  c.truth = read_trajectory(tp, opts, report);
  if (fs::exists(dir / "LS.csv")) c.ls = read_estimates(dir / "LS.csv", opts, report);
  if (fs::exists(dir / "ESKF.csv")) c.eskf = read_estimates(dir / "ESKF.csv", opts, report);
  return c;
}

PublishedRmse read_rmsd_results(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), 0, "", "cannot open file");
  PublishedRmse out;
  std::string line;
  std::size_t n = 0;
  // e.g. "LS RMSE: 1.57 m", "LS RMSE_2d: 1.038", "ESKF RMSE: ...", "ESKF RMSE_2d: ..."
  static const std::regex re(R"(^\s*(LS|ESKF) RMSE(_2d)?:\s*([-+0-9.eE]+))");
  while (std::getline(in, line)) {
    ++n;
    std::smatch m;
    if (!std::regex_search(line, m, re)) continue;
    const double v = std::stod(m[3].str());
    const bool ls = m[1] == "LS", two_d = m[2].matched;
    (ls ? (two_d ? out.ls_2d : out.ls_3d) : (two_d ? out.eskf_2d : out.eskf_3d)) = v;
  }
  return out;
}

std::optional<EvalWindow> protocol_window(const std::vector<TruthRecord>& truth, Trajectory traj) {
  std::optional<double> start;
  for (const TruthRecord& p : truth) {
    if (!start) {
      const bool s = traj == Trajectory::kA ? (p.x > 49.3 && p.y > -5) : (p.x < 8.6 && p.y < -7);
      if (s) start = p.t;
    }
    if (start) {
      const bool e = traj == Trajectory::kA ? (p.x <= 12 && p.y > 3.4) : (p.x > 8.6 && p.y < -7);
      if (e) return EvalWindow{*start, p.t};
    }
  }
  return std::nullopt;
}

std::vector<TruthRecord> protocol_truth(const std::vector<TruthRecord>& truth, const EvalWindow& w) {
  std::vector<TruthRecord> out;
  for (const TruthRecord& p : truth)
    if (p.t >= w.t_start && p.t <= w.t_end && std::abs(p.z) < kProtocolMaxAbsZ_m) out.push_back(p);
  return out;
}

std::vector<PositionRecord> in_window(const std::vector<PositionRecord>& est, const EvalWindow& w) {
  std::vector<PositionRecord> out;
  for (const PositionRecord& p : est)
    if (p.t >= w.t_start && p.t <= w.t_end) out.push_back(p);
  return out;
}

StaticFile read_static_file(const std::filesystem::path& path, const ReadOptions& opts,
                            ReadReport* report) {
  StaticFile f;
  f.path = path;
  {
    const std::string cond = path.parent_path().parent_path().filename().string();
    const std::string hdir = path.parent_path().filename().string();
    static const std::regex h_re(R"(^height_([0-9]+(\.[0-9]+)?)cm$)");
    static const std::regex d_re(R"(^([0-9]+(\.[0-9]+)?)m\.csv$)");
    std::smatch hm, dm;
    const std::string fname = path.filename().string();
    if (cond != "LOS" && cond != "NLOS")
      throw InputError(path.string(), 0, "", "path must be .../{LOS,NLOS}/height_<h>cm/<d>m.csv");
    if (!std::regex_match(hdir, hm, h_re))
      throw InputError(path.string(), 0, "", "folder must be named height_<h>cm");
    if (!std::regex_match(fname, dm, d_re))
      throw InputError(path.string(), 0, "", "file must be named <d>m.csv");
    f.los = cond == "LOS";
    f.height_m = std::stod(hm[1].str()) * kCmToM;
    f.true_distance_m = std::stod(dm[1].str());
  }
  Table tab(path, opts, report);
  if (!tab.read_header()) return f;  // nothing at all: no ranges obtained
  const std::size_t c_t = tab.column("timestamp"), c_d = tab.column("Distance"),
                    c_rssi = tab.column("RSSI(dBm)"), c_fp = tab.column("RSSI_fp(dBm)"),
                    c_anchor = tab.column("anchor_id");
  while (tab.next_row()) {
    const std::string_view first = tab.cell(0);
    if (!first.empty() && (std::isalpha(static_cast<unsigned char>(first[0])) != 0)) {
      // Summary block: "Distance Mean,<v>", "Distance Std,<v>", "RSSI(dBm) Mean,<v>", ...
      if (first.rfind("Distance Mean", 0) != 0 && !f.had_summary) {
        tab.fail(InputError(tab.name(), tab.line_no(), "timestamp",
                            "must be a number or the summary row 'Distance Mean'"));
        continue;
      }
      f.had_summary = true;
      try {
        if (first == "Distance Mean") f.summary_mean_m = tab.number(1, "Distance Mean");
        if (first == "Distance Std") f.summary_std_m = tab.number(1, "Distance Std");
      } catch (const InputError& e) {
        tab.fail(e);
      }
      continue;
    }
    if (f.had_summary) {
      tab.fail(InputError(tab.name(), tab.line_no(), "timestamp",
                          "no data row may follow the summary rows"));
      continue;
    }
    try {
      const double t = tab.number(c_t, "timestamp");
      const double d = tab.number(c_d, "Distance");
      const std::optional<double> rssi = tab.opt_number(c_rssi, "RSSI(dBm)");
      const std::optional<double> fp = tab.opt_number(c_fp, "RSSI_fp(dBm)");
      tab.number(c_anchor, "anchor_id");  // validated: a corrupt row is not trusted
      if (tab.cells().size() != c_anchor + 1)
        throw InputError(tab.name(), tab.line_no(), "anchor_id",
                         "row must have " + std::to_string(c_anchor + 1) + " cells");
      f.t.push_back(t);
      f.range_m.push_back(d);
      f.rssi_dbm.push_back(rssi);
      f.fp_dbm.push_back(fp);
      tab.kept();
    } catch (const InputError& e) {
      tab.fail(e);
    }
  }
  return f;
}

std::vector<StaticFile> read_static_tree(const std::filesystem::path& root, const ReadOptions& opts,
                                         ReadReport* report) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(root)) throw InputError(root.string(), 0, "", "not a directory");
  std::vector<StaticFile> out;
  for (const char* cond : {"LOS", "NLOS"}) {
    const fs::path cdir = root / cond;
    if (!fs::is_directory(cdir)) continue;
    for (const auto& h : fs::directory_iterator(cdir)) {
      if (!h.is_directory() || h.path().filename().string().rfind("height_", 0) != 0) continue;
      for (const auto& e : fs::directory_iterator(h.path()))
        if (e.is_regular_file() && e.path().extension() == ".csv")
          out.push_back(read_static_file(e.path(), opts, report));
    }
  }
  std::sort(out.begin(), out.end(), [](const StaticFile& a, const StaticFile& b) {
    return std::tuple(!a.los, a.height_m, a.true_distance_m) <
           std::tuple(!b.los, b.height_m, b.true_distance_m);
  });
  return out;
}

}  // namespace uwb::io::hanyang
