// The scalability study's table (include/uwb/sim/scalability.hpp): the three access schemes
// simulated on the thesis lab for N up to max_sim_tags, and their laws (capacity.hpp) to 10^6.
#include "uwb/sim/scalability.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "uwb/sim/channel.hpp"
#include "uwb/sim/rng.hpp"
#include "uwb/sim/simulator.hpp"
#include "uwb/sim/trajectory.hpp"

namespace uwb::sim {

namespace {

// Simulated-duration budget: enough events for a tight estimate, few enough that the whole
// study stays near a minute on a 2-core machine.
constexpr double kDtdoaReceptions = 3e6;     ///< target receptions per DTDoA run
constexpr int kDtdoaCyclesMin = 20, kDtdoaCyclesMax = 500;
constexpr double kUtdoaBlinks = 2e5;         ///< target blinks per UTDoA run
constexpr double kUtdoaMin_s = 0.05, kUtdoaMax_s = 1000;
constexpr double kTwrMin_s = 10;             ///< TWR: at least this long (small N)
constexpr double kTwrSimRoundsMin = 2;       ///< simulate at least this many whole TWR rounds

std::string scalability_tag_id(int i) {
  std::string id = "T";
  id.append(std::to_string(i));   // append, not "T" + ...: GCC 12's false -Wrestrict
  return id;
}

Scenario make_scenario(const ScalabilityOptions& o, const CapacitySetup& su, AccessScheme k,
                       const std::vector<Vec3>& tags, int n, double duration_s) {
  Scenario s;
  s.name = "scalability";
  s.duration_s = duration_s;
  s.seed = o.seed;
  s.site.bounds = o.room;
  s.phy = su.phy;
  s.channel = channel_preset("ideal");   // losses are collisions only; capture_db = 6
  s.outputs.truth_rate_hz = 0;
  s.devices.reserve(o.site.anchors.size() + static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < o.site.anchors.size(); ++i) {
    Device d;
    d.id = o.site.anchors[i].id;
    d.role = (i == 0 && k == AccessScheme::kDtdoa) ? Role::kMaster : Role::kAnchor;
    d.trajectory = make_static(o.site.anchors[i].p_world);
    d.emit_truth = false;
    s.devices.push_back(std::move(d));
  }
  for (int i = 0; i < n; ++i) {
    Device d;
    d.id = scalability_tag_id(i);
    d.role = Role::kTag;
    d.trajectory = make_static(tags[static_cast<std::size_t>(i)]);
    d.listens = k == AccessScheme::kDtdoa;
    d.emit_truth = false;
    s.devices.push_back(std::move(d));
  }
  switch (k) {
    case AccessScheme::kDtdoa: s.protocol = su.dtdoa; break;
    case AccessScheme::kUtdoa: s.protocol = su.utdoa; break;
    case AccessScheme::kTwr: s.protocol = su.twr; break;
  }
  return s;
}

double mean_rate(const std::vector<std::int64_t>& c, double duration_s) {
  double sum = 0;
  for (auto v : c) sum += static_cast<double>(v);
  return sum / (static_cast<double>(c.size()) * duration_s);
}
double min_rate(const std::vector<std::int64_t>& c, double duration_s) {
  return static_cast<double>(*std::min_element(c.begin(), c.end())) / duration_s;
}

double sim_duration_s(const CapacitySetup& su, AccessScheme k, int n) {
  switch (k) {
    case AccessScheme::kDtdoa: {
      // A whole number of cycles: cycle k would start after the end, cycle k - 1 ends inside.
      const double cycles =
          std::clamp(std::ceil(kDtdoaReceptions / (2.0 * su.receivers * (n + su.receivers))),
                     static_cast<double>(kDtdoaCyclesMin), static_cast<double>(kDtdoaCyclesMax));
      return cycles * su.dtdoa_cycle_s;
    }
    case AccessScheme::kUtdoa:
      return std::clamp(kUtdoaBlinks / (n * su.blink_rate_hz), kUtdoaMin_s, kUtdoaMax_s);
    case AccessScheme::kTwr: {
      const double round_s = n * su.receivers * su.twr.slot_s;
      return std::max(kTwrSimRoundsMin, std::ceil(kTwrMin_s / round_s)) * round_s;
    }
  }
  return 0;
}

}  // namespace

Site thesis_lab_site() {
  Site s;
  const auto add = [&](const char* id, double x, double y, double z) {
    Anchor a;
    a.id = id;
    a.p_world = Vec3(x, y, z);
    s.anchors.push_back(std::move(a));
  };
  add("M", 0.300, 0.300, 2.600);
  s.anchors.back().role = "master";
  add("A1", 4.135, 4.500, 0.500);
  add("A2", 7.753, 8.700, 2.600);
  add("A3", 9.500, 2.983, 1.000);
  add("A4", 0.300, 7.652, 1.200);
  add("A5", 3.926, 0.300, 0.800);
  return s;
}

void validate(const ScalabilityOptions& o) {
  const auto fail = [](const std::string& field, const std::string& rule) {
    throw std::invalid_argument(field + ": " + rule);
  };
  if (o.site.anchors.size() < 2) fail("site.anchors", "needs the master and at least one anchor");
  for (std::size_t i = 0; i < o.site.anchors.size(); ++i)
    if (!o.room.contains(o.site.anchors[i].p_world))
      fail("site.anchors[" + std::to_string(i) + "]", "outside the room");
  if (!(o.tag_margin_m >= 0 && 2 * o.tag_margin_m < (o.room.max - o.room.min).head<2>().minCoeff()))
    fail("tag_margin_m", "must be >= 0 and leave room for the tags");
  if (!(o.tag_z_min_m <= o.tag_z_max_m && o.tag_z_min_m >= o.room.min.z() && o.tag_z_max_m <= o.room.max.z()))
    fail("tag_z_min_m", "must be <= tag_z_max_m, both inside the room");
  if (o.max_sim_tags < 1) fail("max_sim_tags", "must be >= 1");
  if (!(o.max_tags >= 1)) fail("max_tags", "must be >= 1");
}

CapacitySetup make_capacity_setup(const ScalabilityOptions& o) {
  validate(o);
  CapacityOptions c;
  c.phy = o.phy;
  c.blink_rate_hz = o.blink_rate_hz;
  c.master = o.site.anchors.front().id;
  for (std::size_t i = 1; i < o.site.anchors.size(); ++i) c.anchors.push_back(o.site.anchors[i].id);
  const Vec3 d = o.room.max - o.room.min;
  c.max_flight_m = std::hypot(d.x(), d.y(), d.z());
  return make_capacity_setup(c);
}

std::vector<Vec3> tag_positions(const ScalabilityOptions& o, std::size_t n) {
  Rng rng(o.seed, "scalability/tags");
  std::vector<Vec3> p(n);
  for (auto& v : p) {
    // One statement per draw, z first: the order GCC gave the three draws when they were the
    // arguments of one Vec3 constructor (unspecified order), so the study's figures did not move.
    const double z = rng.uniform(o.tag_z_min_m, o.tag_z_max_m);
    const double y = rng.uniform(o.room.min.y() + o.tag_margin_m, o.room.max.y() - o.tag_margin_m);
    const double x = rng.uniform(o.room.min.x() + o.tag_margin_m, o.room.max.x() - o.tag_margin_m);
    v = Vec3(x, y, z);
  }
  return p;
}

std::vector<double> one_three_steps(double max) {
  std::vector<double> v;
  for (double dec = 1; dec <= max; dec *= 10) {
    v.push_back(dec);
    if (3 * dec <= max) v.push_back(3 * dec);
  }
  if (v.empty() || v.back() < max) v.push_back(max);
  return v;
}

ScalabilityRow simulate_scalability_point(const ScalabilityOptions& o, const CapacitySetup& su,
                                          AccessScheme k, const std::vector<Vec3>& tags, int n) {
  if (n < 1 || static_cast<std::size_t>(n) > tags.size())
    throw std::invalid_argument("n: must be in [1, tags.size()]");
  ScalabilityRow p;
  p.n_tags = n;
  p.scheme = k;
  p.simulated = true;
  p.duration_s = sim_duration_s(su, k, n);
  p.analytic_rate_hz = analytic_rate_hz(su, k, n);
  p.analytic_occupancy = analytic_occupancy(su, k, n);
  const double d = p.duration_s;
  Scenario s = make_scenario(o, su, k, tags, n, d);
  switch (k) {
    case AccessScheme::kDtdoa: {
      DtdoaCycleCounter c(su.receivers, n);
      const SimStats st = simulate(s, c);
      const auto& done = c.complete();
      p.rate_hz = mean_rate(done, d);
      p.min_tag_rate_hz = min_rate(done, d);
      p.occupancy = static_cast<double>(st.frames) * su.dtdoa_air_s / d;
      p.frames = st.frames;
      p.collisions = st.lost_collision;
      break;
    }
    case AccessScheme::kUtdoa: {
      UtdoaBlinkCounter c(su.receivers, n);
      const SimStats st = simulate(s, c);
      c.finish();
      p.rate_hz = mean_rate(c.fix(), d);
      p.min_tag_rate_hz = min_rate(c.fix(), d);
      p.rate_all_hz = mean_rate(c.all(), d);
      p.occupancy = static_cast<double>(st.frames) * su.blink_air_s / d;
      p.frames = st.frames;
      p.collisions = st.lost_collision;
      // The same scenario and seed with capture disabled (the draws diverge from the first
      // reception that capture decides differently, so the two differ by sampling noise too).
      s.channel.capture_db = std::numeric_limits<double>::infinity();
      UtdoaBlinkCounter nc(su.receivers, n);
      simulate(s, nc);
      nc.finish();
      p.rate_nocapture_hz = mean_rate(nc.fix(), d);
      break;
    }
    case AccessScheme::kTwr: {
      TwrSetCounter c(s, su.receivers);
      const SimStats st = simulate(s, c);
      const auto done = c.complete();
      p.rate_hz = mean_rate(done, d);
      p.min_tag_rate_hz = min_rate(done, d);
      // Each exchange is three frames: poll, response, final.
      p.occupancy = static_cast<double>(st.frames) / 3.0 *
                    (su.poll_air_s + su.resp_air_s + su.final_air_s) / d;
      p.frames = st.frames;
      p.collisions = st.lost_collision;
      break;
    }
  }
  return p;
}

ScalabilityTable scalability_study(const ScalabilityOptions& o, const ScalabilityProgress& progress) {
  ScalabilityTable t;
  t.setup = make_capacity_setup(o);
  t.saturation = saturation(t.setup);
  t.simulated_n = one_three_steps(o.max_sim_tags);
  std::vector<double> all_n = one_three_steps(o.max_tags);
  all_n.insert(all_n.end(), t.simulated_n.begin(), t.simulated_n.end());
  std::sort(all_n.begin(), all_n.end());
  all_n.erase(std::unique(all_n.begin(), all_n.end()), all_n.end());
  const std::vector<Vec3> tags = tag_positions(o, static_cast<std::size_t>(o.max_sim_tags));

  const std::size_t total = t.simulated_n.size() * std::size(kAccessSchemes);
  std::size_t done = 0;
  for (double n : all_n) {
    const bool simulate =
        std::find(t.simulated_n.begin(), t.simulated_n.end(), n) != t.simulated_n.end();
    for (AccessScheme k : kAccessSchemes) {
      if (!simulate) {
        ScalabilityRow p;
        p.n_tags = n;
        p.scheme = k;
        p.analytic_rate_hz = analytic_rate_hz(t.setup, k, n);
        p.analytic_occupancy = analytic_occupancy(t.setup, k, n);
        t.rows.push_back(p);
        continue;
      }
      t.rows.push_back(simulate_scalability_point(o, t.setup, k, tags, static_cast<int>(n)));
      ++done;
      if (progress) progress(t.rows.back(), done, total);
    }
  }
  return t;
}

}  // namespace uwb::sim
