// The Monte Carlo of Table 2.2, simulation-free (relative/way_montecarlo.hpp).
#include "uwb/relative/way_montecarlo.hpp"

#include <algorithm>
#include <cmath>

#include "uwb/core/check.hpp"
#include "uwb/core/stats.hpp"
#include "uwb/relative/procrustes.hpp"

namespace uwb::relative {
namespace {

constexpr int kNodes = kWayTableStatic + 1;  // with the moving node 0
constexpr int kSigmas = 5;

// Thesis Table 2.2 [mm]: [stat][sigma][node]; stat 0..3 = mu_s, mu_u, sigma_s, sigma_u.
constexpr double kThesis[4][kSigmas][kWayTableStatic] = {
    {{0, 0, 0, 0}, {-2, -2, -3, -1}, {4, -1, -1, -3}, {-3, -18, -8, -3}, {11, 14, 23, 7}},
    {{0, 0, 0, 0}, {-2, -5, -3, -1}, {1, -6, 1, 8}, {5, -11, 3, -15}, {-17, -23, -13, -26}},
    {{0, 0, 0, 0}, {78, 72, 75, 75}, {150, 157, 150, 150}, {229, 228, 236, 222},
     {313, 291, 289, 294}},
    {{0, 0, 0, 0}, {88, 83, 89, 87}, {192, 191, 189, 189}, {257, 280, 268, 285},
     {359, 370, 381, 376}}};

}  // namespace

std::string WayMonteCarloOptions::validate() const {
  if (sigma_rho_m.empty()) return "sigma_rho_m: must not be empty";
  for (double s : sigma_rho_m)
    if (!(s >= 0) || !std::isfinite(s)) return "sigma_rho_m: every value must be >= 0 and finite";
  if (!(area_m > 0) || !std::isfinite(area_m)) return "area_m: must be > 0 and finite";
  if (!(step_m > 0) || !(step_m < area_m)) return "step_m: must be in (0, area_m)";
  if (!(turn_min_rad >= 0) || !(turn_max_rad >= turn_min_rad) ||
      !(turn_max_rad <= std::numbers::pi))
    return "turn_min_rad, turn_max_rad: need 0 <= turn_min_rad <= turn_max_rad <= pi";
  if (const std::string w = way.validate(); !w.empty()) return "way." + w;
  return {};
}

WayLayout draw_way_layout(const WayMonteCarloOptions& o, const Draw& uniform01) {
  UWB_CHECK(o.validate().empty(), "draw_way_layout: invalid WayMonteCarloOptions");
  const auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * uniform01(); };
  WayLayout l;
  for (Vec2& p : l.p_static) p = Vec2(uniform(0, o.area_m), uniform(0, o.area_m));
  const auto inside = [&](const Vec2& p) {
    return p.x() >= 0 && p.x() <= o.area_m && p.y() >= 0 && p.y() <= o.area_m;
  };
  for (;;) {
    l.p0[0] = Vec2(uniform(0, o.area_m), uniform(0, o.area_m));
    const double h = uniform(0, 2 * std::numbers::pi);
    const double mag = uniform(o.turn_min_rad, o.turn_max_rad);
    l.turn_rad = uniform01() < 0.5 ? -mag : mag;
    l.p0[1] = l.p0[0] + o.step_m * Vec2(std::cos(h), std::sin(h));
    l.p0[2] = l.p0[1] + o.step_m * Vec2(std::cos(h + l.turn_rad), std::sin(h + l.turn_rad));
    if (inside(l.p0[1]) && inside(l.p0[2])) return l;
  }
}

WayTrial run_way_trial(const WayLayout& l, double sigma_rho_m, const Draw& normal,
                       const WayOptions& opts) {
  Way way(kNodes, opts);
  WayEpoch out;
  for (int k = 0; k < 3; ++k) {
    Points<2> p(2, kNodes);
    p.col(0) = l.p0[static_cast<std::size_t>(k)];
    for (int i = 0; i < kWayTableStatic; ++i) p.col(i + 1) = l.p_static[static_cast<std::size_t>(i)];
    WayInput in;
    in.range_m = MatX::Zero(kNodes, kNodes);
    for (int i = 0; i < kNodes; ++i)
      for (int j = i + 1; j < kNodes; ++j) {
        const double r = (p.col(i) - p.col(j)).norm() + sigma_rho_m * normal();  // (2.12)
        in.range_m(i, j) = in.range_m(j, i) = r;
      }
    // Node 0's turn between its steps k -> k+1 and k+1 -> k+2, known on board (its sign only).
    if (k == 2) in.turn = l.turn_rad > 0 ? Turn::kCounterClockwise : Turn::kClockwise;
    out = way.push(in);
  }
  WayTrial t;
  t.status = out.status;
  t.no_map = std::none_of(out.located.begin(), out.located.end(), [](bool b) { return b; });
  if (!uwb::usable(out.status)) return t;
  // The truth in node 0's frame as Way defines it: origin at node 0 at epoch k, x-axis along
  // its first step, y-axis to the left.
  const Vec2 x_axis = (l.p0[1] - l.p0[0]).normalized();
  Mat2 frame_R_site;
  frame_R_site << x_axis.x(), x_axis.y(), -x_axis.y(), x_axis.x();
  Points<2> truth(2, kWayTableStatic), est(2, kWayTableStatic);
  for (int i = 0; i < kWayTableStatic; ++i) {
    truth.col(i) = frame_R_site * (l.p_static[static_cast<std::size_t>(i)] - l.p0[0]);
    est.col(i) = out.p_node0.col(i + 1);
    t.frame_error2_m2[static_cast<std::size_t>(i)] = (est.col(i) - truth.col(i)).squaredNorm();
  }
  // The flip: a reflection fitting better than any rotation means Way chose the mirror map.
  ProcrustesOptions with_reflection;
  with_reflection.allow_reflection = true;
  const auto any = align_procrustes<2>(est, truth, VecX(), with_reflection);
  t.wrong_flip = any.status == SolveStatus::kOk && any.dst_T_src.reflection();
  // Evaluation alignment (proper rotation + translation, static nodes only).
  const auto al = align_procrustes<2>(est, truth);
  const RigidTransform<2> T = al.status == SolveStatus::kOk ? al.dst_T_src : RigidTransform<2>{};
  for (int i = 0; i < kWayTableStatic; ++i)
    t.error_m[static_cast<std::size_t>(i)] = T.apply(VecD<2>(est.col(i))) - truth.col(i);
  // Node 0's path at k+1, k+2 (the last two path points: one per epoch, all located).
  const std::size_t n = out.path.size();
  for (int q = 0; q < 2 && n >= 3; ++q) {
    const Vec2 truth0 = frame_R_site * (l.p0[static_cast<std::size_t>(q + 1)] - l.p0[0]);
    t.path_error2_m2[static_cast<std::size_t>(q)] =
        (T.apply(VecD<2>(out.path[n - 2 + static_cast<std::size_t>(q)])) - truth0)
            .squaredNorm();
  }
  return t;
}

WayTableRow summarize_way_trials(double sigma_rho_m, std::span<const WayTrial> v) {
  WayTableRow s;
  s.sigma_rho_m = sigma_rho_m;
  s.trials = static_cast<std::int64_t>(v.size());
  std::vector<double> e[kWayTableStatic][2], f2[kWayTableStatic], p2[2];
  for (const WayTrial& t : v) {
    if (t.status == SolveStatus::kAmbiguousFlip) {
      ++s.no_turn;
      continue;
    }
    if (t.status == SolveStatus::kDegenerateGeometry) {
      ++(t.no_map ? s.degenerate : s.other);
      continue;
    }
    if (t.status == SolveStatus::kTooFewMeasurements) {
      ++s.too_few;
      continue;
    }
    if (!uwb::usable(t.status)) {
      ++s.other;
      continue;
    }
    if (t.wrong_flip) {
      ++s.wrong_flip;
      continue;
    }
    ++s.usable;
    for (int i = 0; i < kWayTableStatic; ++i) {
      for (int a = 0; a < 2; ++a) {
        const double x = t.error_m[static_cast<std::size_t>(i)](a);
        e[i][a].push_back(x);
        s.max_abs_m = std::max(s.max_abs_m, std::abs(x));
      }
      f2[i].push_back(t.frame_error2_m2[static_cast<std::size_t>(i)]);
    }
    for (int q = 0; q < 2; ++q) p2[q].push_back(t.path_error2_m2[static_cast<std::size_t>(q)]);
  }
  if (s.usable == 0) return s;
  for (int i = 0; i < kWayTableStatic; ++i) {
    for (int a = 0; a < 2; ++a) {
      s.mu_m[static_cast<std::size_t>(i)](a) = mean(e[i][a]);
      s.sd_m[static_cast<std::size_t>(i)](a) = sd(e[i][a]);
    }
    s.frame_rms_m[static_cast<std::size_t>(i)] = std::sqrt(mean(f2[i]));
  }
  for (int q = 0; q < 2; ++q) s.path_rms_m[static_cast<std::size_t>(q)] = std::sqrt(mean(p2[q]));
  return s;
}

double way_table22_thesis_mm(int stat, int sigma_index, int node) {
  UWB_CHECK(stat >= 0 && stat < 4 && sigma_index >= 0 && sigma_index < kSigmas && node >= 0 &&
            node < kWayTableStatic,
            "way_table22_thesis_mm: index out of range");
  return kThesis[stat][sigma_index][node];
}

}  // namespace uwb::relative
