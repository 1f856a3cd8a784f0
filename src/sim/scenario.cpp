#include "uwb/sim/scenario.hpp"

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

namespace uwb::sim {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& rule) {
  throw std::invalid_argument(path + ": " + rule);
}

std::string dev(std::size_t k) { return "devices[" + std::to_string(k) + "]"; }

// Runs a parameter validator and prefixes its "field: rule" message with `path`.
template <class F>
void nested(const std::string& path, F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    fail(path + "." + std::string(e.what()).substr(0, std::string(e.what()).find(':')),
         std::string(e.what()).substr(std::string(e.what()).find(':') + 2));
  }
}

}  // namespace

int Scenario::find_device(const std::string& id) const noexcept {
  for (std::size_t i = 0; i < devices.size(); ++i)
    if (devices[i].id == id) return static_cast<int>(i);
  return -1;
}

int Scenario::find_body(const std::string& id) const noexcept {
  for (std::size_t i = 0; i < bodies.size(); ++i)
    if (bodies[i].id == id) return static_cast<int>(i);
  return -1;
}

void validate(const Scenario& s) {
  if (!(std::isfinite(s.duration_s) && s.duration_s > 0)) fail("duration_s", "must be > 0");
  const Box& b = s.site.bounds;
  if (!(b.min.allFinite() && b.max.allFinite() && (b.min.array() < b.max.array()).all()))
    fail("site.bounds", "min must be < max on every axis");
  if (!std::isfinite(s.site.floor_z)) fail("site.floor_z", "must be finite");
  for (std::size_t i = 0; i < s.site.obstacles.size(); ++i)
    nested("site.obstacles[" + std::to_string(i) + "]", [&] { validate(s.site.obstacles[i]); });
  nested("phy", [&] { validate(s.phy); });
  nested("channel", [&] { validate(s.channel); });

  std::set<std::string> body_ids;
  for (std::size_t i = 0; i < s.bodies.size(); ++i) {
    const Body& body = s.bodies[i];
    const std::string path = "bodies[" + std::to_string(i) + "]";
    if (body.id.empty()) fail(path + ".id", "must not be empty");
    if (!body_ids.insert(body.id).second) fail(path + ".id", "duplicate id '" + body.id + "'");
    if (!body.trajectory) fail(path + ".trajectory", "is required");
    if (body.emit_imu && !(body.imu_rate_hz > 0 && body.imu_rate_hz <= 10000))
      fail(path + ".imu.rate_hz", "must be within (0, 10000]");
    if (!(body.acc_sigma_mps2 >= 0) || !(body.gyro_sigma_rps >= 0))
      fail(path + ".imu", "noise sigmas must be >= 0");
  }

  std::set<std::string> ids;
  int masters = 0;
  for (std::size_t k = 0; k < s.devices.size(); ++k) {
    const Device& d = s.devices[k];
    if (d.id.empty()) fail(dev(k) + ".id", "must not be empty");
    if (!ids.insert(d.id).second) fail(dev(k) + ".id", "duplicate id '" + d.id + "'");
    if (!d.trajectory) fail(dev(k) + ".trajectory", "is required");
    if (!d.body.empty() && s.find_body(d.body) < 0)
      fail(dev(k) + ".on", "unknown body '" + d.body + "'");
    nested(dev(k) + ".clock", [&] { validate(d.clock); });
    if (!(std::isfinite(d.antenna_delay_s) && std::abs(d.antenna_delay_s) <= 1e-6))
      fail(dev(k) + ".antenna_delay_s", "must be within +-1e-6");
    if (!(std::isfinite(d.bias_m) && std::abs(d.bias_m) <= 100))
      fail(dev(k) + ".bias_m", "must be within +-100");
    if (!(std::isfinite(d.sigma_m) && d.sigma_m >= 0 && d.sigma_m <= 10))
      fail(dev(k) + ".sigma_m", "must be within [0, 10]");
    if (d.role == Role::kMaster) ++masters;
    if (d.role != Role::kTag && d.body.empty() && !b.contains(d.trajectory->position(0), 1e-9))
      fail(dev(k) + ".position", "outside site.bounds");
  }
  if (s.devices.empty()) fail("devices", "needs at least one device");

  const auto need_device = [&](const std::string& path, const std::string& id) {
    if (s.find_device(id) < 0) fail(path, "unknown device '" + id + "'");
  };
  const auto positive = [&](const std::string& path, double v) {
    if (!(std::isfinite(v) && v > 0)) fail(path, "must be > 0");
  };
  const auto frame = [&](const std::string& path, int bytes) {
    if (bytes < 5 || bytes > 127) fail(path, "must be within [5, 127] bytes");
  };

  if (const auto* p = std::get_if<DtdoaProtocol>(&s.protocol)) {
    if (p->master.empty() && masters != 1)
      fail("protocol.master", "name it, or give exactly one device role master (found " +
                                  std::to_string(masters) + ")");
    if (!p->master.empty()) need_device("protocol.master", p->master);
    for (std::size_t i = 0; i < p->order.size(); ++i)
      need_device("protocol.order[" + std::to_string(i) + "]", p->order[i]);
    positive("protocol.slot_s", p->slot_s);
    positive("protocol.pair_gap_s", p->pair_gap_s);
    if (!(p->cycle_s >= 0)) fail("protocol.cycle_s", "must be >= 0");
    frame("protocol.frame_bytes", p->frame_bytes);
  } else if (const auto* p = std::get_if<TwrProtocol>(&s.protocol)) {
    for (std::size_t i = 0; i < p->pairs.size(); ++i) {
      const std::string path = "protocol.pairs[" + std::to_string(i) + "]";
      need_device(path + "[0]", p->pairs[i].first);
      need_device(path + "[1]", p->pairs[i].second);
      if (p->pairs[i].first == p->pairs[i].second) fail(path, "a device cannot range itself");
    }
    for (std::size_t i = 0; i < p->nodes.size(); ++i)
      need_device("protocol.nodes[" + std::to_string(i) + "]", p->nodes[i]);
    positive("protocol.slot_s", p->slot_s);
    positive("protocol.reply_s", p->reply_s);
    if (p->on_air_bits != 40 && p->on_air_bits != 32) fail("protocol.on_air_bits", "must be 40 or 32");
    frame("protocol.poll_bytes", p->poll_bytes);
    frame("protocol.response_bytes", p->response_bytes);
    frame("protocol.final_bytes", p->final_bytes);
    const double exchange = (p->scheme == TwrProtocol::Scheme::kDoubleSided ? 2 : 1) * p->reply_s;
    if (exchange >= p->slot_s)
      fail("protocol.slot_s", "must be longer than the exchange's reply delays (" +
                                  std::to_string(exchange) + " s)");
  } else if (const auto* p = std::get_if<UtdoaProtocol>(&s.protocol)) {
    positive("protocol.blink_rate_hz", p->blink_rate_hz);
    if (!(p->period_jitter_s >= 0)) fail("protocol.period_jitter_s", "must be >= 0");
    frame("protocol.blink_bytes", p->blink_bytes);
    if (!p->sync_anchor.empty()) {
      need_device("protocol.sync_anchor", p->sync_anchor);
      positive("protocol.sync_period_s", p->sync_period_s);
      frame("protocol.sync_bytes", p->sync_bytes);
    }
  }

  if (!(std::isfinite(s.outputs.truth_rate_hz) && s.outputs.truth_rate_hz >= 0))
    fail("outputs.truth_rate_hz", "must be >= 0");
  for (std::size_t i = 0; i < s.outputs.cir_receivers.size(); ++i)
    need_device("outputs.cir_receivers[" + std::to_string(i) + "]", s.outputs.cir_receivers[i]);
}

double dtdoa_cycle_s(const DtdoaProtocol& p, std::size_t n_anchors) {
  return p.cycle_s > 0 ? p.cycle_s : static_cast<double>(n_anchors + 1) * p.slot_s;
}

double dtdoa_cycle_s(const Scenario& s) {
  const auto* p = std::get_if<DtdoaProtocol>(&s.protocol);
  if (!p) throw std::invalid_argument("protocol: not dtdoa");
  std::size_t n = p->order.size();
  if (p->order.empty())
    for (const Device& d : s.devices) n += d.role == Role::kAnchor;
  return dtdoa_cycle_s(*p, n);
}

Site site_of(const Scenario& s, MountedAnchors mounted) {
  const auto* dtdoa = std::get_if<DtdoaProtocol>(&s.protocol);
  const bool named = dtdoa && !dtdoa->master.empty();
  Site site;
  for (const Device& d : s.devices) {
    if (d.role == Role::kTag) continue;
    if (!d.body.empty() && mounted == MountedAnchors::kReject)
      throw std::invalid_argument("anchor " + d.id + " is mounted on body " + d.body +
                                  "; the site needs fixed anchors");
    Anchor a;
    a.id = d.id;
    a.p_world = d.trajectory->position(0);
    if (named ? d.id == dtdoa->master : d.role == Role::kMaster) a.role = "master";
    if (!d.body.empty()) a.role = "mounted";
    site.anchors.push_back(std::move(a));
  }
  return site;
}

}  // namespace uwb::sim
