// Reader for the MILUV dataset's DS-TWR ranges, passive-listening stamps, motion capture and
// devkit configuration, the DS-TWR recomputation from the raw stamps and the per-epoch distance
// matrices (miluv.hpp). CSV files are read line by line with a header-resolved column table;
// every cell the reader uses is parsed strictly (the whole cell must be a finite number or
// integer), so a corrupt cell is reported with its file, 1-based line and column name.
// uwb_range.csv has one quoted cell with a comma inside ("(11, 2)"), so its rows are split with
// quotes respected (csv_table.hpp). The YAML configuration holds vectors as strings "[x, y, z]";
// those are parsed here with the line of the YAML node in the message.
#include "uwb/io/miluv.hpp"

#include "csv_table.hpp"
#include "uwb/core/check.hpp"
#include "uwb/solve/epochs.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <string_view>
#include <tuple>

namespace uwb::io::miluv {
namespace {

namespace fs = std::filesystem;

/// Largest accepted deviation of a mocap quaternion's norm from 1.
constexpr double kQuatNormTol = 1e-3;

using detail::printable;
using detail::split;
using detail::trim;

/// Header-resolved CSV source (the dataset readers' shared table, csv_table.hpp); an empty file
/// is an error here.
class Table : public detail::CsvTable {
 public:
  using CsvTable::CsvTable;
  void read_header() {
    if (!CsvTable::read_header()) throw InputError(name(), 0, "", "empty file").with_kind("empty");
  }
};

/// Adds one file's report to a total (records counted by the caller, after duplicates).
void add_report(ReadReport& total, const ReadReport& rep) {
  const std::size_t records = total.records;
  total.merge(rep);
  total.records = records;
}

YAML::Node load_yaml(const fs::path& path) {
  if (!fs::is_regular_file(path))
    throw InputError(path.string(), 0, "", "cannot open file").with_kind("io");
  try {
    return YAML::LoadFile(path.string());
  } catch (const YAML::Exception& e) {
    throw InputError(path.string(), static_cast<std::size_t>(e.mark.line + 1), "",
                     "malformed YAML: " + e.msg);
  }
}

std::size_t yaml_line(const YAML::Node& n) {
  return n.Mark().line < 0 ? 0 : static_cast<std::size_t>(n.Mark().line + 1);
}

/// "[x, y, z]" (the devkit's form; a YAML sequence of three numbers is accepted too).
Vec3 yaml_vec3(const YAML::Node& n, const fs::path& file, const std::string& field) {
  std::vector<std::string> parts;
  if (n.IsSequence()) {
    for (const auto& e : n) parts.push_back(e.IsScalar() ? e.Scalar() : std::string("?"));
  } else if (n.IsScalar()) {
    std::string_view s = trim(n.Scalar());
    if (s.size() < 2 || s.front() != '[' || s.back() != ']')
      throw InputError(file.string(), yaml_line(n), field, "must be \"[x, y, z]\" (got '" +
                       printable(s) + "')");
    for (std::string_view p : split(s.substr(1, s.size() - 2))) parts.emplace_back(p);
  }
  if (parts.size() != 3)
    throw InputError(file.string(), yaml_line(n), field, "must hold 3 numbers");
  Vec3 v;
  for (int k = 0; k < 3; ++k) {
    const std::string& p = parts[static_cast<std::size_t>(k)];
    double x = 0;
    const auto [ptr, ec] = std::from_chars(p.data(), p.data() + p.size(), x);
    if (p.empty() || ec != std::errc{} || ptr != p.data() + p.size() || !std::isfinite(x))
      throw InputError(file.string(), yaml_line(n), field,
                       "must hold finite numbers (got '" + printable(p) + "')");
    v(k) = x;
  }
  return v;
}

int yaml_id(const YAML::Node& key, const fs::path& file) {
  const std::string s = key.IsScalar() ? key.Scalar() : std::string();
  int v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc{} || ptr != s.data() + s.size() || v < 0)
    throw InputError(file.string(), yaml_line(key), s, "id must be a non-negative integer");
  return v;
}

}  // namespace

DsTwrRange ds_twr_range(const DsTwrStamps& s, double c_mps, double period_ns) {
  DsTwrRange out;
  // Each interval of one exchange is physically in [0, period): reduce it there and count the
  // whole periods removed.
  auto interval = [&](double later, double earlier) {
    const double d = later - earlier;
    const double k = std::floor(d / period_ns);
    out.wraps += static_cast<int>(std::abs(k));
    return d - k * period_ns;
  };
  const double ra1 = interval(s.rx2_ns, s.tx1_ns), ra2 = interval(s.rx3_ns, s.rx2_ns);
  const double db1 = interval(s.tx2_ns, s.rx1_ns), db2 = interval(s.tx3_ns, s.tx2_ns);
  if (!(db2 > 0)) {
    out.ok = false;
    return out;
  }
  out.tof_ns = 0.5 * (ra1 - ra2 / db2 * db1);  // data README: the double-reply DS-TWR
  out.range_m = out.tof_ns * 1e-9 * c_mps;
  return out;
}

std::vector<RangeRow> read_ranges(const fs::path& path, const std::string& robot,
                                  const ReadOptions& opts, ReadReport* report) {
  if (report) *report = {};
  Table tab(path, opts, report);
  tab.read_header();
  struct Col {
    const char* name;
    double RangeRow::*field;
  };
  static const Col kNumbers[] = {{"timestamp", &RangeRow::t_s}, {"range", &RangeRow::range_m}};
  // Optional (miluv.hpp): empty or non-finite is read as missing and counted.
  struct OptCol {
    const char* name;
    std::optional<double> RangeRow::*field;
  };
  static const OptCol kOptional[] = {
      {"gt_range", &RangeRow::gt_range_m},   {"bias", &RangeRow::bias_m},
      {"range_raw", &RangeRow::range_raw_m}, {"std", &RangeRow::std_m},
      {"fpp1", &RangeRow::fpp1_dbm},         {"fpp2", &RangeRow::fpp2_dbm},
      {"skew1", &RangeRow::skew1_ppm},       {"skew2", &RangeRow::skew2_ppm},
  };
  struct Stamp {
    const char* name;
    double DsTwrStamps::*field;
  };
  static const Stamp kStamps[] = {
      {"tx1", &DsTwrStamps::tx1_ns}, {"rx1", &DsTwrStamps::rx1_ns}, {"tx2", &DsTwrStamps::tx2_ns},
      {"rx2", &DsTwrStamps::rx2_ns}, {"tx3", &DsTwrStamps::tx3_ns}, {"rx3", &DsTwrStamps::rx3_ns},
  };
  std::vector<std::size_t> cols, opt_cols, stamp_cols;
  for (const Col& c : kNumbers) cols.push_back(tab.column(c.name));
  for (const OptCol& c : kOptional) opt_cols.push_back(tab.column(c.name));
  for (const Stamp& c : kStamps) stamp_cols.push_back(tab.column(c.name));
  const std::size_t c_from = tab.column("from_id"), c_to = tab.column("to_id");
  std::vector<RangeRow> out;
  while (tab.next_row()) {
    try {
      RangeRow r;
      r.file = tab.name();
      r.line = tab.line_no();
      r.robot = robot;
      r.initiator = tab.id(c_from, "from_id");
      r.responder = tab.id(c_to, "to_id");
      for (std::size_t k = 0; k < cols.size(); ++k)
        r.*(kNumbers[k].field) = tab.number(cols[k], kNumbers[k].name);
      for (std::size_t k = 0; k < opt_cols.size(); ++k)
        r.*(kOptional[k].field) = tab.opt_number(opt_cols[k], kOptional[k].name);
      for (std::size_t k = 0; k < stamp_cols.size(); ++k)
        r.stamps.*(kStamps[k].field) = tab.number(stamp_cols[k], kStamps[k].name);
      if (r.initiator == r.responder)
        throw InputError(tab.name(), tab.line_no(), "to_id",
                         "initiator and responder must be different nodes")
            .with_kind("inconsistent");
      out.push_back(std::move(r));
      tab.kept();
    } catch (const InputError& e) {
      tab.fail(e);
    }
  }
  return out;
}

std::vector<PassiveRow> read_passive(const fs::path& path, const ReadOptions& opts,
                                     ReadReport* report) {
  if (report) *report = {};
  Table tab(path, opts, report);
  tab.read_header();
  struct Col {
    const char* name;
    double PassiveRow::*field;
  };
  static const Col kNumbers[] = {
      {"timestamp", &PassiveRow::t_s},        {"timestamp_n", &PassiveRow::t_exchange_s},
      {"rx1", &PassiveRow::p1_ns},
      {"rx2", &PassiveRow::p2_ns},            {"rx3", &PassiveRow::p3_ns},
      {"tx1_n", &PassiveRow::tx1_ns},         {"rx1_n", &PassiveRow::rx1_ns},
      {"tx2_n", &PassiveRow::tx2_ns},         {"rx2_n", &PassiveRow::rx2_ns},
      {"tx3_n", &PassiveRow::tx3_ns},         {"rx3_n", &PassiveRow::rx3_ns},
      {"skew1", &PassiveRow::cfo1_ppm},       {"skew2", &PassiveRow::cfo2_ppm},
      {"skew3", &PassiveRow::cfo3_ppm},       {"skew1_n", &PassiveRow::cfo_r1_ppm},
      {"skew2_n", &PassiveRow::cfo_i2_ppm},
  };
  // Optional (miluv.hpp): empty or non-finite is read as missing and counted.
  struct OptCol {
    const char* name;
    std::optional<double> PassiveRow::*field;
  };
  static const OptCol kOptional[] = {
      {"fpp1", &PassiveRow::fpp1_dbm},      {"fpp2", &PassiveRow::fpp2_dbm},
      {"fpp3", &PassiveRow::fpp3_dbm},      {"range_n", &PassiveRow::range_ir_m},
      {"gt_range_n", &PassiveRow::gt_range_ir_m},
  };
  std::vector<std::size_t> cols, opt_cols;
  for (const Col& c : kNumbers) cols.push_back(tab.column(c.name));
  for (const OptCol& c : kOptional) opt_cols.push_back(tab.column(c.name));
  const std::size_t c_my = tab.column("my_id"), c_from = tab.column("from_id"),
                    c_to = tab.column("to_id");
  std::vector<PassiveRow> out;
  while (tab.next_row()) {
    try {
      PassiveRow r;
      r.file = tab.name();
      r.line = tab.line_no();
      r.listener = tab.id(c_my, "my_id");
      r.initiator = tab.id(c_from, "from_id");
      r.responder = tab.id(c_to, "to_id");
      for (std::size_t k = 0; k < cols.size(); ++k)
        r.*(kNumbers[k].field) = tab.number(cols[k], kNumbers[k].name);
      for (std::size_t k = 0; k < opt_cols.size(); ++k)
        r.*(kOptional[k].field) = tab.opt_number(opt_cols[k], kOptional[k].name);
      if (r.listener == r.initiator || r.listener == r.responder || r.initiator == r.responder)
        throw InputError(tab.name(), tab.line_no(), "my_id",
                         "listener, initiator and responder must be three different nodes")
            .with_kind("inconsistent");
      out.push_back(r);
      tab.kept();
    } catch (const InputError& e) {
      tab.fail(e);
    }
  }
  return out;
}

std::vector<Pose> read_mocap(const fs::path& path, const ReadOptions& opts, ReadReport* report) {
  if (report) *report = {};
  Table tab(path, opts, report);
  tab.read_header();
  const std::size_t c_t = tab.column("timestamp"), c_x = tab.column("pose.position.x"),
                    c_y = tab.column("pose.position.y"), c_z = tab.column("pose.position.z"),
                    c_qx = tab.column("pose.orientation.x"), c_qy = tab.column("pose.orientation.y"),
                    c_qz = tab.column("pose.orientation.z"), c_qw = tab.column("pose.orientation.w");
  std::vector<Pose> out;
  while (tab.next_row()) {
    try {
      Pose p;
      p.t_s = tab.number(c_t, "timestamp");
      p.p_world = Vec3(tab.number(c_x, "pose.position.x"), tab.number(c_y, "pose.position.y"),
                       tab.number(c_z, "pose.position.z"));
      Eigen::Quaterniond q(tab.number(c_qw, "pose.orientation.w"),
                           tab.number(c_qx, "pose.orientation.x"),
                           tab.number(c_qy, "pose.orientation.y"),
                           tab.number(c_qz, "pose.orientation.z"));
      if (std::abs(q.norm() - 1) > kQuatNormTol)
        throw InputError(tab.name(), tab.line_no(), "pose.orientation.w",
                         "quaternion norm must be 1 (got " + std::to_string(q.norm()) + ")")
            .with_kind("out-of-range");
      p.world_q_body = q.normalized();
      if (!out.empty() && !(p.t_s > out.back().t_s))
        throw InputError(tab.name(), tab.line_no(), "timestamp", "must increase")
            .with_kind("inconsistent");
      out.push_back(p);
      tab.kept();
    } catch (const InputError& e) {
      tab.fail(e);
    }
  }
  return out;
}

std::optional<Pose> pose_at(const std::vector<Pose>& poses, double t_s, double max_gap_s) {
  const auto it = std::lower_bound(poses.begin(), poses.end(), t_s,
                                   [](const Pose& p, double t) { return p.t_s < t; });
  if (it == poses.end()) return std::nullopt;
  if (it->t_s == t_s) return *it;
  if (it == poses.begin()) return std::nullopt;
  const Pose& b = *it;
  const Pose& a = *(it - 1);
  if (b.t_s - a.t_s > max_gap_s) return std::nullopt;
  const double u = (t_s - a.t_s) / (b.t_s - a.t_s);
  Pose p;
  p.t_s = t_s;
  p.p_world = (1 - u) * a.p_world + u * b.p_world;
  p.world_q_body = a.world_q_body.slerp(u, b.world_q_body);
  return p;
}

std::map<int, Vec3> read_anchors(const fs::path& path, const std::string& constellation) {
  const YAML::Node root = load_yaml(path);
  const YAML::Node c = root[constellation];
  if (!c || !c.IsMap())
    throw InputError(path.string(), 0, constellation, "no such anchor constellation")
        .with_kind("missing-field");
  std::map<int, Vec3> out;
  for (const auto& kv : c) {
    const int id = yaml_id(kv.first, path);
    out[id] = yaml_vec3(kv.second, path, constellation + "." + kv.first.Scalar());
  }
  return out;
}

std::map<int, TagArm> read_tags(const fs::path& path) {
  const YAML::Node root = load_yaml(path);
  if (!root.IsMap()) throw InputError(path.string(), 1, "", "must be a mapping robot -> tags");
  std::map<int, TagArm> out;
  for (const auto& robot : root) {
    const std::string name = robot.first.Scalar();
    if (!robot.second.IsMap())
      throw InputError(path.string(), yaml_line(robot.second), name,
                       "must be a mapping tag id -> \"[x, y, z]\"");
    for (const auto& kv : robot.second) {
      const int id = yaml_id(kv.first, path);
      if (out.count(id))
        throw InputError(path.string(), yaml_line(kv.first), name + "." + kv.first.Scalar(),
                         "tag id already given").with_kind("duplicate-id");
      out[id] = TagArm{name, yaml_vec3(kv.second, path, name + "." + kv.first.Scalar())};
    }
  }
  return out;
}

std::string read_constellation(const fs::path& experiments_csv, const std::string& experiment) {
  Table tab(experiments_csv, ReadOptions{}, nullptr);
  tab.read_header();
  const std::size_t c_exp = tab.column("experiment"), c_con = tab.column("anchor_constellation");
  while (tab.next_row())
    if (tab.cell(c_exp, "experiment") == experiment)
      return std::string(tab.cell(c_con, "anchor_constellation"));
  throw InputError(experiments_csv.string(), 0, "experiment",
                   "no row for experiment '" + experiment + "'").with_kind("missing-field");
}

Experiment read_experiment(const fs::path& dir, const std::optional<fs::path>& devkit_config,
                           const ReadOptions& opts, ReadReport* report) {
  if (!fs::is_directory(dir))
    throw InputError(dir.string(), 0, "", "not a directory").with_kind("io");
  Experiment e;
  e.dir = dir;
  const fs::path d = fs::absolute(dir).lexically_normal();
  const fs::path leaf = d.filename().empty() ? d.parent_path() : d;
  e.name = leaf.filename().string();
  e.nlos_anchors = nlos_anchors(e.name);
  const fs::path cfg = devkit_config ? *devkit_config : leaf.parent_path() / "devkit" / "config";
  e.constellation = read_constellation(cfg / "experiments.csv", leaf.filename().string());
  e.anchors = read_anchors(cfg / "uwb" / "anchors.yaml", e.constellation);
  e.tags = read_tags(cfg / "uwb" / "tags.yaml");

  std::vector<fs::path> robots;
  for (const auto& ent : fs::directory_iterator(dir))
    if (ent.is_directory() && (fs::is_regular_file(ent.path() / "uwb_passive.csv") ||
                               fs::is_regular_file(ent.path() / "uwb_range.csv")))
      robots.push_back(ent.path());
  std::sort(robots.begin(), robots.end());
  if (robots.empty())
    throw InputError(dir.string(), 0, "", "no robot folder with a uwb_passive.csv or uwb_range.csv")
        .with_kind("io");

  ReadReport total;
  // One exchange heard by one listener is one measurement; its row is in the folder of each
  // robot of I and R. The exchange's initiator stamps identify it.
  std::set<std::tuple<int, int, int, double, double>> seen;
  // A range row likewise (identical cells in both folders): keyed by I, R and I's stamps.
  std::set<std::tuple<int, int, double, double>> seen_range;
  for (const fs::path& r : robots) {
    const std::string robot = r.filename().string();
    ReadReport rep;
    e.mocap[robot] = read_mocap(r / "mocap.csv", opts, &rep);
    add_report(total, rep);
    if (fs::is_regular_file(r / "uwb_passive.csv")) {
      rep = {};
      for (PassiveRow& row : read_passive(r / "uwb_passive.csv", opts, &rep)) {
        if (!seen.emplace(row.listener, row.initiator, row.responder, row.tx1_ns, row.rx2_ns)
                 .second) {
          ++e.passive_duplicates;
          continue;
        }
        e.passive.push_back(std::move(row));
        ++total.records;
      }
      add_report(total, rep);
    }
    if (fs::is_regular_file(r / "uwb_range.csv")) {
      rep = {};
      for (RangeRow& row : read_ranges(r / "uwb_range.csv", robot, opts, &rep)) {
        if (!seen_range.emplace(row.initiator, row.responder, row.stamps.tx1_ns, row.stamps.rx2_ns)
                 .second) {
          ++e.range_duplicates;
          continue;
        }
        e.ranges.push_back(std::move(row));
        ++total.records;
      }
      add_report(total, rep);
    }
  }
  std::stable_sort(e.passive.begin(), e.passive.end(),
                   [](const PassiveRow& a, const PassiveRow& b) {
                     return a.t_exchange_s < b.t_exchange_s;
                   });
  std::stable_sort(e.ranges.begin(), e.ranges.end(),
                   [](const RangeRow& a, const RangeRow& b) { return a.t_s < b.t_s; });
  if (report) *report = std::move(total);
  return e;
}

std::optional<Vec3> node_position(const Experiment& e, int id, double t_s, double max_gap_s) {
  if (const auto a = e.anchors.find(id); a != e.anchors.end()) return a->second;
  const auto tag = e.tags.find(id);
  if (tag == e.tags.end()) return std::nullopt;
  const auto m = e.mocap.find(tag->second.robot);
  if (m == e.mocap.end()) return std::nullopt;
  const auto pose = pose_at(m->second, t_s, max_gap_s);
  if (!pose) return std::nullopt;
  return Vec3(pose->p_world + pose->world_q_body * tag->second.body_p_tag);
}

std::set<int> nlos_anchors(const std::string& experiment) {
  // The data README (miluv section): anchors 1, 3 and 4 behind styrofoam, plastic and wood.
  if (experiment == "cirObstacles_3_random_0") return {1, 3, 4};
  return {};
}

LinkClass link_class(const Experiment& e, int a, int b) {
  const bool aa = e.anchors.count(a) > 0, ba = e.anchors.count(b) > 0;
  if (aa && ba) return LinkClass::kAnchorAnchor;
  if (aa || ba) {
    const int anchor = aa ? a : b;
    return e.nlos_anchors.count(anchor) ? LinkClass::kTagAnchorNlos : LinkClass::kTagAnchorLos;
  }
  const auto ta = e.tags.find(a), tb = e.tags.find(b);
  const bool same =
      ta != e.tags.end() && tb != e.tags.end() && ta->second.robot == tb->second.robot;
  return same ? LinkClass::kTagTagSame : LinkClass::kTagTagRobots;
}

std::string anchor_list(const Experiment& e, bool nlos) {
  std::string out;
  for (const auto& [id, p] : e.anchors) {
    if ((e.nlos_anchors.count(id) > 0) != nlos) continue;
    if (!out.empty()) out += ',';
    out += std::to_string(id);
  }
  return out;
}

std::string link_name(const Experiment& e, LinkClass c) {
  switch (c) {
    case LinkClass::kAnchorAnchor: return "anchor-anchor";
    case LinkClass::kTagAnchorLos: return "tag-anchor LOS (" + anchor_list(e, false) + ")";
    case LinkClass::kTagAnchorNlos: return "tag-anchor NLOS (" + anchor_list(e, true) + ")";
    case LinkClass::kTagTagRobots: return "tag-tag, two robots";
    case LinkClass::kTagTagSame: return "tag-tag, same robot";
  }
  return "?";
}

std::optional<double> lever_arm_distance_m(const Experiment& e, int a, int b) {
  const auto ta = e.tags.find(a), tb = e.tags.find(b);
  if (ta == e.tags.end() || tb == e.tags.end() || ta->second.robot != tb->second.robot)
    return std::nullopt;
  return (ta->second.body_p_tag - tb->second.body_p_tag).norm();
}

std::optional<double> anchor_distance_m(const Experiment& e, int a, int b) {
  const auto pa = e.anchors.find(a), pb = e.anchors.find(b);
  if (pa == e.anchors.end() || pb == e.anchors.end()) return std::nullopt;
  return (pa->second - pb->second).norm();
}

EpochGraph epoch_graph(const Experiment& e, const DistanceMatrices& dm, const EpochMatrices& ep,
                       const KnownLinks& known) {
  const int n = static_cast<int>(dm.nodes.size());
  EpochGraph g;
  g.range_m = ep.measured_m;
  g.weight = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (ep.mask(i, j)) g.weight(i, j) = 1;
  g.links_measured = static_cast<int>(ep.links());
  const auto add = [&](int i, int j, double d) {
    if (g.weight(i, j) > 0) return;
    g.range_m(i, j) = g.range_m(j, i) = d;
    g.weight(i, j) = g.weight(j, i) = 1;
    ++g.links_added;
  };
  g.is_tag.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) g.is_tag[static_cast<std::size_t>(i)] = static_cast<std::size_t>(i) >= dm.n_anchors;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const int a = dm.nodes[static_cast<std::size_t>(i)];
      const int b = dm.nodes[static_cast<std::size_t>(j)];
      const bool ai = !g.is_tag[static_cast<std::size_t>(i)];
      const bool bj = !g.is_tag[static_cast<std::size_t>(j)];
      if (known.anchor_anchor && ai && bj)
        if (const auto d = anchor_distance_m(e, a, b)) add(i, j, *d);
      if (known.lever_arms && !ai && !bj)
        if (const auto d = lever_arm_distance_m(e, a, b)) add(i, j, *d);
    }
  return g;
}

std::string MatrixOptions::validate() const {
  if (!(epoch_s > 0) || !std::isfinite(epoch_s)) return "epoch_s: must be finite and > 0";
  if (!(max_mocap_gap_s > 0) || !std::isfinite(max_mocap_gap_s))
    return "max_mocap_gap_s: must be finite and > 0";
  if (t0_s && !std::isfinite(*t0_s)) return "t0_s: must be finite";
  return {};
}

int DistanceMatrices::index_of(int id) const {
  const auto it = std::find(nodes.begin(), nodes.end(), id);
  return it == nodes.end() ? -1 : static_cast<int>(it - nodes.begin());
}

DistanceMatrices build_distance_matrices(const Experiment& e, const MatrixOptions& o) {
  UWB_CHECK(o.validate().empty(), "build_distance_matrices: invalid MatrixOptions");
  DistanceMatrices m;
  m.options = o;
  for (const auto& [id, p] : e.anchors) m.nodes.push_back(id);
  m.n_anchors = m.nodes.size();
  for (const auto& [id, arm] : e.tags)
    if (!e.anchors.count(id)) m.nodes.push_back(id);
  const Eigen::Index n = static_cast<Eigen::Index>(m.nodes.size());
  if (e.ranges.empty()) return m;

  const double t0 = o.t0_s ? *o.t0_s : e.ranges.front().t_s;  // ranges are sorted by time
  const double t_last = e.ranges.back().t_s;
  if (t_last < t0) {
    m.ranges_before_t0 = e.ranges.size();
    return m;
  }
  const std::size_t n_epochs = static_cast<std::size_t>(std::floor((t_last - t0) / o.epoch_s)) + 1;
  // Ranges of each epoch and pair (i < j).
  std::vector<std::map<std::pair<int, int>, std::vector<double>>> bins(n_epochs);
  for (const RangeRow& r : e.ranges) {
    const int a = m.index_of(r.initiator), b = m.index_of(r.responder);
    if (a < 0 || b < 0) {
      ++m.unknown_node_ranges;
      continue;
    }
    if (r.t_s < t0) {
      ++m.ranges_before_t0;
      continue;
    }
    // A range within solve::kEpochTimeTolerance_s of a bin's start is that bin's (epochs.hpp:
    // never a float boundary), so ranges logged on the bins' grid land where their times say.
    const std::size_t k = std::min(
        n_epochs - 1,
        static_cast<std::size_t>(std::floor((r.t_s - t0 + solve::kEpochTimeTolerance_s) / o.epoch_s)));
    bins[k][{std::min(a, b), std::max(a, b)}].push_back(r.range_m);
  }

  m.epochs.resize(n_epochs);
  for (std::size_t k = 0; k < n_epochs; ++k) {
    EpochMatrices& ep = m.epochs[k];
    ep.t_begin_s = t0 + static_cast<double>(k) * o.epoch_s;
    ep.t_end_s = ep.t_begin_s + o.epoch_s;
    ep.t_mid_s = ep.t_begin_s + 0.5 * o.epoch_s;
    ep.measured_m = Eigen::MatrixXd::Zero(n, n);
    ep.n_ranges = Eigen::MatrixXi::Zero(n, n);
    ep.mask.setConstant(n, n, false);
    for (auto& [ij, v] : bins[k]) {
      double d = 0;
      if (o.reduce == MatrixOptions::Reduce::kMean) {
        for (double x : v) d += x;
        d /= static_cast<double>(v.size());
      } else {
        std::sort(v.begin(), v.end());
        const std::size_t h = v.size() / 2;
        d = v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
      }
      const auto [i, j] = ij;
      ep.measured_m(i, j) = ep.measured_m(j, i) = d;
      ep.n_ranges(i, j) = ep.n_ranges(j, i) = static_cast<int>(v.size());
      ep.mask(i, j) = ep.mask(j, i) = true;
    }
    ep.truth_p_world = Eigen::Matrix3Xd::Zero(3, n);
    ep.truth_valid.setConstant(n, false);
    for (Eigen::Index i = 0; i < n; ++i) {
      const auto p = node_position(e, m.nodes[static_cast<std::size_t>(i)], ep.t_mid_s,
                                   o.max_mocap_gap_s);
      if (!p) continue;
      ep.truth_p_world.col(i) = *p;
      ep.truth_valid(i) = true;
    }
    ep.truth_m = Eigen::MatrixXd::Zero(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = i + 1; j < n; ++j)
        if (ep.truth_valid(i) && ep.truth_valid(j))
          ep.truth_m(i, j) = ep.truth_m(j, i) =
              (ep.truth_p_world.col(i) - ep.truth_p_world.col(j)).norm();
  }
  return m;
}

}  // namespace uwb::io::miluv
