// The discrete-event radio network of simulator.hpp: frames, receptions, collisions, and the
// TWR, UTDoA and DTDoA (thesis 2.5) protocols as device firmware runs them.
//
// Time is true time in seconds (double: 0.5 ps resolution over an hour). A frame is scheduled
// by the RMARKER instant its sender programs on its own clock (as DW1000 delayed TX does); its
// preamble starts one SHR earlier and it lasts frame_airtime_s. It is resolved ("finalized")
// once no frame that starts later can overlap it at any receiver: at its end plus twice the
// largest time of flight inside the site. Only then are its receptions drawn and delivered, so
// whether two frames collide follows from their timing alone.
#include "uwb/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <stdexcept>
#include <string>
#include <vector>

#include "uwb/core/constants.hpp"
#include "uwb/sim/cir.hpp"

namespace uwb::sim {

namespace {

constexpr double kC = kSpeedOfLight_mps;
constexpr double kGravity_mps2 = 9.80665;

enum class FrameKind : std::uint8_t { kDtdoa, kPoll, kResponse, kFinal, kBlink, kSync };

struct Frame {
  int sender = 0;
  FrameKind kind = FrameKind::kDtdoa;
  double t_start = 0, t_rmarker = 0, t_end = 0;
  std::int64_t seq = 0;
  std::int64_t tx_ticks = 0;
  Vec3 p_tx = Vec3::Zero();
  int dest = -1;        ///< addressed frames (TWR): the one receiver
  int exchange = -1;    ///< TWR: index of the exchange
  bool fallback = false;  ///< DTDoA anchor frame on its own timing (sent only if the master was missed)
  Payload payload;
  /// Frames whose airtime may overlap this one at some receiver (copies: either frame may be
  /// resolved and recycled first).
  struct Other {
    int sender;
    double t_start, t_end;
    Vec3 p_tx;
  };
  std::vector<Other> overlaps;
};

struct Node {
  Clock clock;
  TrajectoryPtr traj;
  bool is_static = false;
  Vec3 p_static = Vec3::Zero();
  double delay_s = 0;  ///< uncalibrated antenna delay + constant bias / c, on each of its links
  double sigma_m = 0;  ///< extra per-reception noise on its links
  Vec3 position(double t) const { return is_static ? p_static : traj->position(t); }
};

enum class EvType : std::uint8_t { kTx, kFinalize, kTimer };
enum class Timer : std::uint8_t { kTruth, kImu, kDtdoaCycle, kTwrSlot, kBlink, kSync };

struct Event {
  double t;
  std::uint64_t order;  // insertion order breaks ties, so runs are deterministic
  EvType type;
  Timer timer;
  int a;
  bool operator>(const Event& o) const { return t != o.t ? t > o.t : order > o.order; }
};

// A TWR exchange in flight.
struct Exchange {
  int init = 0, resp = 0;
  std::int64_t tx1 = 0, rx1 = 0, tx2 = 0, rx2 = 0, tx3 = 0, rx3 = 0;
  LinkDraw last;
};

// What a DTDoA anchor knows of the master's current cycle (it relays it, thesis 2.5.1).
struct AnchorSync {
  std::int64_t m_seq = -1;
  std::int64_t m_tx1 = 0, m_rx1 = 0, m_tx2 = 0, m_rx2 = 0;
  bool have2 = false;
  std::int64_t scheduled_cycle = -1;  ///< newest cycle whose frames are scheduled
  double local_rx1 = 0;               ///< its clock when it last heard the master's first frame
  int misses = 0;                     ///< cycles in a row sent on its own timing
};

/// Cycles an anchor keeps its slot on its own clock after losing the master.
constexpr int kMaxFallbackCycles = 10;

class Engine {
 public:
  Engine(const Scenario& s, Sink& sink, const RunOptions& opt)
      : s_(s), sink_(sink), opt_(opt), seed_(opt.seed.value_or(s.seed)),
        rng_(seed_, "radio"), channel_(s.channel, s.site.obstacles) {
    validate(s_);
    const Vec3 span = s_.site.bounds.max - s_.site.bounds.min;
    max_tof_s_ = span.norm() / kC;
    nodes_.reserve(s_.devices.size());
    for (const Device& d : s_.devices) {
      Node n{Clock(d.clock, mix_seed(seed_, stream_id("clock-walk/" + d.id))), d.trajectory,
             d.trajectory->is_static(), d.trajectory->position(0),
             d.antenna_delay_s + d.bias_m / kC, d.sigma_m};
      nodes_.push_back(std::move(n));
      if (d.listens) listeners_.push_back(static_cast<int>(nodes_.size() - 1));
      if (d.listens && d.role != Role::kTag)
        anchor_listeners_.push_back(static_cast<int>(nodes_.size() - 1));
    }
    cir_rx_.assign(s_.devices.size(), false);
    if (s_.outputs.cir)
      for (const std::string& id : s_.outputs.cir_receivers)
        cir_rx_[static_cast<std::size_t>(s_.find_device(id))] = true;
    shr_s_ = shr_s(s_.phy);
  }

  SimStats run() {
    if (s_.outputs.truth_rate_hz > 0) {
      emit_static_truth();
      timer(0, Timer::kTruth, 0);
    }
    for (std::size_t b = 0; b < s_.bodies.size(); ++b)
      if (s_.bodies[b].emit_imu) timer(0, Timer::kImu, static_cast<int>(b));
    std::visit([this](const auto& p) { start(p); }, s_.protocol);

    const double end = s_.duration_s;
    double next_progress = 0;
    while (!queue_.empty()) {
      const Event e = queue_.top();
      // Frames that started before the end are still resolved after it.
      if (e.t > end && e.type != EvType::kFinalize) {
        queue_.pop();
        continue;
      }
      queue_.pop();
      if (opt_.progress && e.t >= next_progress) {
        opt_.progress(std::min(e.t, end));
        next_progress = e.t + end * 0.005;
      }
      switch (e.type) {
        case EvType::kTx: start_tx(e.a); break;
        case EvType::kFinalize: finalize(e.a); break;
        case EvType::kTimer: on_timer(e.timer, e.a, e.t); break;
      }
    }
    if (opt_.progress) opt_.progress(end);
    return stats_;
  }

 private:
  // ---- scheduling -----------------------------------------------------------------------
  void push(double t, EvType type, Timer timer, int a) {
    queue_.push(Event{t, order_++, type, timer, a});
  }
  void timer(double t, Timer which, int a) { push(t, EvType::kTimer, which, a); }

  int new_frame() {
    if (!free_frames_.empty()) {
      const int i = free_frames_.back();
      free_frames_.pop_back();
      frames_[static_cast<std::size_t>(i)] = Frame{};
      return i;
    }
    frames_.emplace_back();
    return static_cast<int>(frames_.size() - 1);
  }

  // Schedules a frame whose RMARKER leaves `sender` at true time t_rmarker.
  int schedule(int sender, FrameKind kind, double t_rmarker, int bytes, std::int64_t seq,
               int dest = -1, int exchange = -1) {
    const int i = new_frame();
    Frame& f = frames_[static_cast<std::size_t>(i)];
    f.sender = sender;
    f.kind = kind;
    f.t_rmarker = t_rmarker;
    f.t_start = t_rmarker - shr_s_;
    f.t_end = f.t_start + frame_airtime_s(s_.phy, bytes);
    f.seq = seq;
    f.dest = dest;
    f.exchange = exchange;
    if (f.t_start < now_ - 1e-12)
      throw std::invalid_argument(
          "protocol: a reply was scheduled before its frame could start (reply_s too short for "
          "the frame airtime of " + std::to_string(f.t_end - f.t_start) + " s)");
    push(f.t_start, EvType::kTx, Timer::kTruth, i);
    return i;
  }

  // Schedules a frame at local time `local_s` of the sender's clock.
  int schedule_local(int sender, FrameKind kind, double local_s, int bytes, std::int64_t seq,
                     int dest = -1, int exchange = -1) {
    const double t = nodes_[static_cast<std::size_t>(sender)].clock.true_s(local_s);
    return schedule(sender, kind, t, bytes, seq, dest, exchange);
  }

  void start_tx(int fi) {
    now_ = frames_[static_cast<std::size_t>(fi)].t_start;
    // (May schedule frames, so frames_ may grow: take the reference after it.)
    if (frames_[static_cast<std::size_t>(fi)].fallback && !dtdoa_fallback_goes(fi)) {
      free_frames_.push_back(fi);
      return;
    }
    Frame& f = frames_[static_cast<std::size_t>(fi)];
    Node& sender = nodes_[static_cast<std::size_t>(f.sender)];
    f.p_tx = sender.position(f.t_rmarker);
    f.tx_ticks = stamp(sender, f.t_rmarker);
    if (f.kind == FrameKind::kDtdoa) fill_dtdoa_payload(f);
    if (f.kind == FrameKind::kPoll) exchanges_[static_cast<std::size_t>(f.exchange)].tx1 = f.tx_ticks;
    if (f.kind == FrameKind::kResponse) exchanges_[static_cast<std::size_t>(f.exchange)].tx2 = f.tx_ticks;
    if (f.kind == FrameKind::kFinal) exchanges_[static_cast<std::size_t>(f.exchange)].tx3 = f.tx_ticks;
    ++stats_.frames;
    // Any frame still active may overlap this one at some receiver.
    for (int gi : active_) {
      Frame& g = frames_[static_cast<std::size_t>(gi)];
      if (g.t_end + max_tof_s_ >= f.t_start - max_tof_s_) {
        g.overlaps.push_back({f.sender, f.t_start, f.t_end, f.p_tx});
        f.overlaps.push_back({g.sender, g.t_start, g.t_end, g.p_tx});
      }
    }
    active_.push_back(fi);
    push(f.t_end + 2 * max_tof_s_, EvType::kFinalize, Timer::kTruth, fi);
  }

  // The sender's TX stamp: its clock at the RMARKER, plus its antenna delay (the stamp is
  // taken digitally; the antenna delay is on the way out, so it is added to the flight).
  std::int64_t stamp(Node& n, double t) { return n.clock.stamp(t, rng_); }

  void finalize(int fi) {
    // Moved out: delivering may schedule replies, which may grow frames_.
    const Frame f = std::move(frames_[static_cast<std::size_t>(fi)]);
    now_ = f.t_end + 2 * max_tof_s_;
    active_.erase(std::find(active_.begin(), active_.end(), fi));
    switch (f.kind) {
      case FrameKind::kDtdoa:
        for (int r : listeners_) receive(f, r);
        break;
      case FrameKind::kBlink:
      case FrameKind::kSync:
        for (int r : anchor_listeners_) receive(f, r);
        break;
      case FrameKind::kPoll:
      case FrameKind::kResponse:
      case FrameKind::kFinal:
        if (!receive(f, f.dest)) {
          ++stats_.twr_failed;
        }
        break;
    }
    free_frames_.push_back(fi);
  }

  // Draws and delivers one reception; false if it was lost.
  bool receive(const Frame& f, int r) {
    if (r == f.sender) return false;
    Node& rn = nodes_[static_cast<std::size_t>(r)];
    const Vec3 p_rx = rn.position(f.t_rmarker);
    const double rho = (p_rx - f.p_tx).norm();
    const LinkDraw d = channel_.draw(f.p_tx, p_rx, rho, rng_, s_.channel.report_power);
    if (d.lost) {
      ++(d.out_of_range ? stats_.lost_range : stats_.lost_channel);
      return false;
    }
    if (!f.overlaps.empty() && !survives(f, r, p_rx, rho)) return false;
    // Arrival of the RMARKER at the receiver's stamp: flight, first-path error, the two
    // devices' constant biases, and the uncalibrated antenna delays of both ends.
    const Node& sn = nodes_[static_cast<std::size_t>(f.sender)];
    double error_m = d.error_m;
    if (sn.sigma_m > 0 || rn.sigma_m > 0)
      error_m += std::sqrt(sn.sigma_m * sn.sigma_m + rn.sigma_m * rn.sigma_m) * rng_.normal();
    const double t_arr = f.t_rmarker + (rho + error_m) / kC + sn.delay_s + rn.delay_s;
    const std::int64_t rx_ticks = rn.clock.stamp(t_arr, rng_);
    ++stats_.receptions;
    if (cir_rx_[static_cast<std::size_t>(r)]) emit_cir(f, r, p_rx, t_arr, d);
    deliver(f, r, t_arr, rx_ticks, d);
    return true;
  }

  // Collision and half-duplex check against the frames that overlapped f in time.
  bool survives(const Frame& f, int r, const Vec3& p_rx, double rho) {
    const double a0 = f.t_start + rho / kC, a1 = f.t_end + rho / kC;
    double p_f = std::numeric_limits<double>::quiet_NaN();
    for (const Frame::Other& g : f.overlaps) {
      if (g.sender == r) {  // the receiver was transmitting
        if (g.t_start < a1 && g.t_end > a0) {
          ++stats_.lost_half_duplex;
          return false;
        }
        continue;
      }
      if (g.sender == f.sender) continue;
      const Vec3 p_g = g.p_tx;
      const double tof_g = (p_rx - p_g).norm() / kC;
      if (!(g.t_start + tof_g < a1 && g.t_end + tof_g > a0)) continue;
      const double p_g_dbm = channel_.mean_rx_dbm(p_g, p_rx);
      if (p_g_dbm < s_.channel.sensitivity_dbm) continue;  // too weak to matter
      if (std::isnan(p_f)) p_f = channel_.mean_rx_dbm(f.p_tx, p_rx);
      if (!(p_f - p_g_dbm >= s_.channel.capture_db)) {
        ++stats_.lost_collision;
        return false;
      }
    }
    return true;
  }

  void deliver(const Frame& f, int r, double t_arr, std::int64_t rx_ticks, const LinkDraw& d) {
    switch (f.kind) {
      case FrameKind::kDtdoa: on_dtdoa_rx(f, r, t_arr, rx_ticks, d); break;
      case FrameKind::kBlink:
      case FrameKind::kSync: emit_rx(f, r, t_arr, rx_ticks, d); break;
      case FrameKind::kPoll:
      case FrameKind::kResponse:
      case FrameKind::kFinal: on_twr_rx(f, r, t_arr, rx_ticks, d); break;
    }
  }

  void emit_rx(const Frame& f, int r, double t_arr, std::int64_t rx_ticks, const LinkDraw& d) {
    RxEvent e;
    e.t = t_arr;
    e.rx = r;
    e.tx = f.sender;
    e.seq = f.seq;
    e.tx_ticks = f.tx_ticks;
    e.rx_ticks = rx_ticks;
    e.payload = f.payload.n > 0 ? &f.payload : nullptr;
    e.rx_dbm = static_cast<float>(d.rx_dbm);
    e.fp_dbm = static_cast<float>(d.fp_dbm);
    sink_.on_rx(e);
  }

  void record(const Record& r) {
    ++stats_.records;
    sink_.on_record(r);
  }

  // ---- DTDoA (thesis 2.5) -----------------------------------------------------------------
  void start(const DtdoaProtocol& p) {
    master_ = p.master.empty() ? -1 : s_.find_device(p.master);
    if (master_ < 0)
      for (std::size_t i = 0; i < s_.devices.size(); ++i)
        if (s_.devices[i].role == Role::kMaster) master_ = static_cast<int>(i);
    if (p.order.empty()) {
      for (std::size_t i = 0; i < s_.devices.size(); ++i)
        if (s_.devices[i].role == Role::kAnchor) slot_of_.emplace_back(static_cast<int>(i));
    } else {
      for (const std::string& id : p.order) slot_of_.push_back(s_.find_device(id));
    }
    if (slot_of_.empty()) throw std::invalid_argument("protocol.order: DTDoA needs anchors");
    anchor_slot_.assign(s_.devices.size(), 0);
    for (std::size_t k = 0; k < slot_of_.size(); ++k)
      anchor_slot_[static_cast<std::size_t>(slot_of_[k])] = static_cast<int>(k + 1);
    sync_.assign(s_.devices.size(), AnchorSync{});
    const double air = frame_airtime_s(s_.phy, p.frame_bytes);
    if (p.pair_gap_s < air)
      throw std::invalid_argument("protocol.pair_gap_s: shorter than one frame (" +
                                  std::to_string(air) + " s)");
    if (p.slot_s < p.pair_gap_s + air)
      throw std::invalid_argument("protocol.slot_s: shorter than pair_gap_s plus one frame");
    const double needed = static_cast<double>(slot_of_.size() + 1) * p.slot_s;
    cycle_s_ = dtdoa_cycle_s(p, slot_of_.size());
    if (cycle_s_ < needed - 1e-12)
      throw std::invalid_argument("protocol.cycle_s: shorter than (anchors + 1) * slot_s = " +
                                  std::to_string(needed) + " s");
    // The master's first frame 1 ms into the run, on its own clock.
    master_local0_ = nodes_[static_cast<std::size_t>(master_)].clock.local_s(0) + 1e-3;
    cycle_ = 0;
    timer(0, Timer::kDtdoaCycle, 0);
  }

  void dtdoa_cycle(double t) {
    const auto& p = std::get<DtdoaProtocol>(s_.protocol);
    const double l1 = master_local0_ + static_cast<double>(cycle_) * cycle_s_;
    Node& m = nodes_[static_cast<std::size_t>(master_)];
    const double t1 = m.clock.true_s(l1);
    if (t1 > s_.duration_s) return;
    schedule(master_, FrameKind::kDtdoa, std::max(t1, t), p.frame_bytes, 2 * cycle_);
    schedule_local(master_, FrameKind::kDtdoa, l1 + p.pair_gap_s, p.frame_bytes, 2 * cycle_ + 1);
    ++cycle_;
    const double next = m.clock.true_s(master_local0_ + static_cast<double>(cycle_) * cycle_s_);
    // Wake up one SHR early so the next master frame is scheduled before it starts.
    timer(std::max(t, next - 2 * shr_s_ - 1e-6), Timer::kDtdoaCycle, 0);
  }

  void on_dtdoa_rx(const Frame& f, int r, double t_arr, std::int64_t rx_ticks, const LinkDraw& d) {
    emit_rx(f, r, t_arr, rx_ticks, d);
    const int slot = anchor_slot_[static_cast<std::size_t>(r)];
    if (f.sender != master_ || slot == 0) return;
    // An anchor heard the master: note it and schedule its own two frames Delta_{k,m} =
    // k * slot_s after the master's first, Delta_i apart (on the anchor's clock).
    const auto& p = std::get<DtdoaProtocol>(s_.protocol);
    AnchorSync& a = sync_[static_cast<std::size_t>(r)];
    if (f.seq % 2 == 0) {
      const std::int64_t cycle = f.seq / 2;
      a.m_seq = f.seq;
      a.m_tx1 = f.tx_ticks;
      a.m_rx1 = rx_ticks;
      a.have2 = false;
      a.scheduled_cycle = cycle;
      a.misses = 0;
      a.local_rx1 = nodes_[static_cast<std::size_t>(r)].clock.local_s(t_arr);
      const double l1 = a.local_rx1 + slot * p.slot_s;
      schedule_local(r, FrameKind::kDtdoa, l1, p.frame_bytes, f.seq);
      schedule_local(r, FrameKind::kDtdoa, l1 + p.pair_gap_s, p.frame_bytes, f.seq + 1);
      schedule_fallback(r, cycle + 1);
    } else if (f.seq == a.m_seq + 1) {
      a.m_tx2 = f.tx_ticks;
      a.m_rx2 = rx_ticks;
      a.have2 = true;
    }
  }

  // An anchor that misses the master's first frame keeps its slot on its own clock, one cycle
  // after the last one it heard (as TDMA firmware does), relaying the master stamps it last
  // had; after kMaxFallbackCycles without the master it falls silent. The frames are queued
  // every cycle and dropped at their start when the master was heard after all.
  void schedule_fallback(int r, std::int64_t cycle) {
    const auto& p = std::get<DtdoaProtocol>(s_.protocol);
    const AnchorSync& a = sync_[static_cast<std::size_t>(r)];
    const int slot = anchor_slot_[static_cast<std::size_t>(r)];
    const double l1 = a.local_rx1 + static_cast<double>(cycle - a.m_seq / 2) * cycle_s_ +
                      slot * p.slot_s;
    for (int part = 0; part < 2; ++part) {
      const int fi = schedule_local(r, FrameKind::kDtdoa, l1 + part * p.pair_gap_s, p.frame_bytes,
                                    2 * cycle + part);
      frames_[static_cast<std::size_t>(fi)].fallback = true;
    }
  }

  bool dtdoa_fallback_goes(int fi) {
    const int sender = frames_[static_cast<std::size_t>(fi)].sender;
    const std::int64_t seq = frames_[static_cast<std::size_t>(fi)].seq;
    AnchorSync& a = sync_[static_cast<std::size_t>(sender)];
    const std::int64_t cycle = seq / 2;
    if (seq % 2 == 1) return a.scheduled_cycle == cycle && a.misses > 0;  // its pair went
    if (a.scheduled_cycle >= cycle || a.misses >= kMaxFallbackCycles) return false;
    a.scheduled_cycle = cycle;
    ++a.misses;
    schedule_fallback(sender, cycle + 1);
    return true;
  }

  void fill_dtdoa_payload(Frame& f) {
    if (f.sender == master_) return;
    const AnchorSync& a = sync_[static_cast<std::size_t>(f.sender)];
    if (a.m_seq < 0) return;
    f.payload.add("m_seq", static_cast<double>(a.m_seq));
    f.payload.add("m_tx1", static_cast<double>(a.m_tx1));
    f.payload.add("m_rx1", static_cast<double>(a.m_rx1));
    if (a.have2) {
      f.payload.add("m_tx2", static_cast<double>(a.m_tx2));
      f.payload.add("m_rx2", static_cast<double>(a.m_rx2));
    }
  }

  // ---- TWR (SS / DS, round robin; WAY all pairs, thesis eq. 2.15) --------------------------
  void start(const TwrProtocol& p) {
    if (p.all_pairs) {
      std::vector<int> nodes;
      if (p.nodes.empty())
        for (std::size_t i = 0; i < s_.devices.size(); ++i) nodes.push_back(static_cast<int>(i));
      else
        for (const std::string& id : p.nodes) nodes.push_back(s_.find_device(id));
      const std::size_t n = nodes.size();
      if (n < 2) throw std::invalid_argument("protocol.nodes: WAY needs at least 2 nodes");
      // (n - 1)^2 slots per round: node i = 0..n-2 ranges in turn with each of the n - 1
      // others (the schedule whose rate is f = 1 / (Delta (n - 1)^2), eq. (2.15)).
      for (std::size_t i = 0; i + 1 < n; ++i)
        for (std::size_t j = 0; j < n; ++j)
          if (j != i) plan_.emplace_back(nodes[i], nodes[j]);
    } else if (!p.pairs.empty()) {
      for (const auto& [a, b] : p.pairs) plan_.emplace_back(s_.find_device(a), s_.find_device(b));
    } else {
      for (std::size_t i = 0; i < s_.devices.size(); ++i) {
        if (s_.devices[i].role != Role::kTag) continue;
        for (std::size_t j = 0; j < s_.devices.size(); ++j)
          if (s_.devices[j].role != Role::kTag)
            plan_.emplace_back(static_cast<int>(i), static_cast<int>(j));
      }
    }
    if (plan_.empty()) throw std::invalid_argument("protocol.pairs: nothing to range");
    // One exchange must fit its slot: replies, then the last frame on air and its flight.
    const bool ds = p.scheme == TwrProtocol::Scheme::kDoubleSided;
    const double exchange_s = shr_s_ + (ds ? 2 : 1) * p.reply_s +
                              frame_airtime_s(s_.phy, ds ? p.final_bytes : p.response_bytes) +
                              2 * max_tof_s_;
    if (p.slot_s < exchange_s)
      throw std::invalid_argument("protocol.slot_s: shorter than one exchange (" +
                                  std::to_string(exchange_s) + " s)");
    exchanges_.resize(plan_.size());
    slot_ = 0;
    timer(0, Timer::kTwrSlot, 0);
  }

  void twr_slot(double t) {
    const auto& p = std::get<TwrProtocol>(s_.protocol);
    const std::size_t k = static_cast<std::size_t>(slot_ % static_cast<std::int64_t>(plan_.size()));
    Exchange& x = exchanges_[k];
    x = Exchange{};
    x.init = plan_[k].first;
    x.resp = plan_[k].second;
    // The poll's RMARKER one SHR into the slot (the preamble starts at the slot boundary).
    schedule(x.init, FrameKind::kPoll, t + shr_s_, p.poll_bytes, slot_, x.resp,
             static_cast<int>(k));
    ++slot_;
    timer(static_cast<double>(slot_) * p.slot_s, Timer::kTwrSlot, 0);
  }

  void on_twr_rx(const Frame& f, int r, double t_arr, std::int64_t rx_ticks, const LinkDraw& d) {
    const auto& p = std::get<TwrProtocol>(s_.protocol);
    Exchange& x = exchanges_[static_cast<std::size_t>(f.exchange)];
    x.last = d;
    const double local = nodes_[static_cast<std::size_t>(r)].clock.local_s(t_arr);
    const bool ds = p.scheme == TwrProtocol::Scheme::kDoubleSided;
    switch (f.kind) {
      case FrameKind::kPoll:
        x.rx1 = rx_ticks;
        schedule_local(r, FrameKind::kResponse, local + p.reply_s, p.response_bytes, f.seq,
                       f.sender, f.exchange);
        break;
      case FrameKind::kResponse:
        x.rx2 = rx_ticks;
        if (ds)
          schedule_local(r, FrameKind::kFinal, local + p.reply_s, p.final_bytes, f.seq, f.sender,
                         f.exchange);
        else
          twr_done(x, t_arr, false, p);
        break;
      case FrameKind::kFinal:
        x.rx3 = rx_ticks;
        twr_done(x, t_arr, true, p);
        break;
      default: break;
    }
  }

  void twr_done(const Exchange& x, double t, bool ds, const TwrProtocol& p) {
    ++stats_.twr_exchanges;
    const int bits = p.on_air_bits;
    const auto w = [bits](std::int64_t v) { return bits == 32 ? wrap32(v) : v; };
    const std::string& ini = s_.devices[static_cast<std::size_t>(x.init)].id;
    const std::string& res = s_.devices[static_cast<std::size_t>(x.resp)].id;
    if (p.emit_twr) {
      TwrRecord tr;
      tr.t = t;
      tr.initiator = ini;
      tr.responder = res;
      tr.scheme = ds ? TwrRecord::Scheme::kDoubleSided : TwrRecord::Scheme::kSingleSided;
      tr.tx1 = w(x.tx1);
      tr.rx1 = w(x.rx1);
      tr.tx2 = w(x.tx2);
      tr.rx2 = w(x.rx2);
      if (ds) {
        tr.tx3 = w(x.tx3);
        tr.rx3 = w(x.rx3);
      }
      record(tr);
    }
    if (p.emit_range) {
      // What the device computes, from the (possibly truncated) stamps it holds.
      const long double ra = static_cast<long double>(tick_diff(x.rx2, x.tx1, bits));
      const long double db = static_cast<long double>(tick_diff(x.tx2, x.rx1, bits));
      long double tof_ticks = (ra - db) / 2;
      if (ds) {
        const long double rb = static_cast<long double>(tick_diff(x.rx3, x.tx2, bits));
        const long double da = static_cast<long double>(tick_diff(x.tx3, x.rx2, bits));
        tof_ticks = (ra * rb - da * db) / (ra + rb + da + db);  // asymmetric DS-TWR
      }
      RangeRecord rr;
      rr.t = t;
      rr.tag = ini;
      rr.anchor = res;
      rr.range_m = static_cast<double>(tof_ticks) * kDwTick_m;
      if (s_.channel.report_power) {
        rr.rssi_dbm = x.last.rx_dbm;
        rr.fp_dbm = x.last.fp_dbm;
      }
      record(rr);
    }
  }

  // ---- UTDoA -----------------------------------------------------------------------------
  void start(const UtdoaProtocol& p) {
    Rng phase(seed_, "utdoa/phase");
    for (std::size_t i = 0; i < s_.devices.size(); ++i) {
      if (s_.devices[i].role != Role::kTag) continue;
      const double t0 = p.poisson ? phase.exponential(1.0 / p.blink_rate_hz)
                                  : phase.uniform(0, 1.0 / p.blink_rate_hz);
      timer(t0, Timer::kBlink, static_cast<int>(i));
    }
    blink_seq_.assign(s_.devices.size(), 0);
    if (!p.sync_anchor.empty()) timer(0, Timer::kSync, s_.find_device(p.sync_anchor));
  }

  void blink(int tag, double t) {
    const auto& p = std::get<UtdoaProtocol>(s_.protocol);
    schedule(tag, FrameKind::kBlink, t + shr_s_, p.blink_bytes,
             blink_seq_[static_cast<std::size_t>(tag)]++);
    const double dt = p.poisson ? rng_.exponential(1.0 / p.blink_rate_hz)
                                : 1.0 / p.blink_rate_hz + rng_.uniform(0, p.period_jitter_s);
    timer(t + dt, Timer::kBlink, tag);
  }

  void sync_frame(int anchor, double t) {
    const auto& p = std::get<UtdoaProtocol>(s_.protocol);
    schedule(anchor, FrameKind::kSync, t + shr_s_, p.sync_bytes, sync_seq_++);
    timer(t + p.sync_period_s, Timer::kSync, anchor);
  }

  // ---- truth, IMU, CIR --------------------------------------------------------------------
  void emit_static_truth() {
    for (std::size_t i = 0; i < s_.devices.size(); ++i) {
      const Device& d = s_.devices[i];
      if (d.emit_truth && nodes_[i].is_static) emit_truth(d.id, *d.trajectory, 0);
    }
  }

  void emit_truth(const std::string& id, const Trajectory& tr, double t) {
    const Pose p = tr.at(t);
    TruthRecord r;
    r.t = t;
    r.id = id;
    r.x = p.p.x();
    r.y = p.p.y();
    r.z = p.p.z();
    r.yaw_rad = p.yaw_rad;
    record(r);
  }

  void truth_tick(double t) {
    for (std::size_t i = 0; i < s_.devices.size(); ++i) {
      const Device& d = s_.devices[i];
      if (d.emit_truth && !nodes_[i].is_static) emit_truth(d.id, *d.trajectory, t);
    }
    for (const Body& b : s_.bodies) emit_truth(b.id, *b.trajectory, t);
    ++truth_k_;
    timer(static_cast<double>(truth_k_) / s_.outputs.truth_rate_hz, Timer::kTruth, 0);
  }

  // Body-frame specific force and rate of a yaw-only rigid body: f = R^T (a - g), w = (0, 0,
  // yaw rate), each axis with white Gaussian noise.
  void imu_tick(int bi, double t) {
    const Body& b = s_.bodies[static_cast<std::size_t>(bi)];
    const Pose p = b.trajectory->at(t);
    const double c = std::cos(p.yaw_rad), s = std::sin(p.yaw_rad);
    const Vec3 f_world = p.a + Vec3(0, 0, kGravity_mps2);
    ImuRecord r;
    r.t = t;
    r.id = b.id;
    r.acc_mps2 = {c * f_world.x() + s * f_world.y() + b.acc_sigma_mps2 * rng_.normal(),
                  -s * f_world.x() + c * f_world.y() + b.acc_sigma_mps2 * rng_.normal(),
                  f_world.z() + b.acc_sigma_mps2 * rng_.normal()};
    r.gyro_rps = {b.gyro_sigma_rps * rng_.normal(), b.gyro_sigma_rps * rng_.normal(),
                  p.yaw_rate_rps + b.gyro_sigma_rps * rng_.normal()};
    record(r);
    const auto k = ++imu_k_[static_cast<std::size_t>(bi)];
    timer(static_cast<double>(k) / b.imu_rate_hz, Timer::kImu, bi);
  }

  void emit_cir(const Frame& f, int r, const Vec3& p_rx, double t_arr, const LinkDraw& d) {
    std::vector<Vec3> people;
    for (const Body& b : s_.bodies)
      if (b.kind == "person") people.push_back(b.trajectory->position(f.t_rmarker));
    CirRecord c = synthesize_cir(CirParams{}, f.p_tx, p_rx, s_.site.bounds, people, d.error_m, rng_);
    c.t = t_arr;
    c.tx = s_.devices[static_cast<std::size_t>(f.sender)].id;
    c.rx = s_.devices[static_cast<std::size_t>(r)].id;
    record(c);
  }

  void on_timer(Timer which, int a, double t) {
    now_ = t;
    switch (which) {
      case Timer::kTruth: truth_tick(t); break;
      case Timer::kImu: imu_tick(a, t); break;
      case Timer::kDtdoaCycle: dtdoa_cycle(t); break;
      case Timer::kTwrSlot: twr_slot(t); break;
      case Timer::kBlink: blink(a, t); break;
      case Timer::kSync: sync_frame(a, t); break;
    }
  }

  const Scenario& s_;
  Sink& sink_;
  RunOptions opt_;
  std::uint64_t seed_;
  Rng rng_;
  Channel channel_;
  double max_tof_s_ = 0, shr_s_ = 0, now_ = 0;
  std::vector<Node> nodes_;
  std::vector<int> listeners_, anchor_listeners_;
  std::vector<bool> cir_rx_;
  std::priority_queue<Event, std::vector<Event>, std::greater<>> queue_;
  std::uint64_t order_ = 0;
  std::vector<Frame> frames_;
  std::vector<int> free_frames_, active_;
  SimStats stats_;
  std::int64_t truth_k_ = 0;
  std::vector<std::int64_t> imu_k_ = std::vector<std::int64_t>(s_.bodies.size(), 0);
  // DTDoA
  int master_ = -1;
  std::vector<int> slot_of_, anchor_slot_;
  std::vector<AnchorSync> sync_;
  double cycle_s_ = 0, master_local0_ = 0;
  std::int64_t cycle_ = 0;
  // TWR
  std::vector<std::pair<int, int>> plan_;
  std::vector<Exchange> exchanges_;
  std::int64_t slot_ = 0;
  // UTDoA
  std::vector<std::int64_t> blink_seq_;
  std::int64_t sync_seq_ = 0;
};

}  // namespace

SimStats simulate(const Scenario& scenario, Sink& sink, const RunOptions& options) {
  Engine engine(scenario, sink, options);
  return engine.run();
}

std::vector<std::string> payload_keys(const Scenario& scenario) {
  std::vector<std::string> keys;
  if (std::holds_alternative<DtdoaProtocol>(scenario.protocol))
    keys = {"m_seq", "m_tx1", "m_rx1", "m_tx2", "m_rx2"};
  if (scenario.channel.report_power) {
    keys.emplace_back("rssi_dbm");
    keys.emplace_back("fp_dbm");
  }
  return keys;
}

RecordSink::RecordSink(const Scenario& scenario, std::function<void(const Record&)> write)
    : scenario_(scenario), write_(std::move(write)) {}

void RecordSink::on_rx(const RxEvent& e) {
  rx_.t = e.t;
  rx_.rx = scenario_.devices[static_cast<std::size_t>(e.rx)].id;
  rx_.tx = scenario_.devices[static_cast<std::size_t>(e.tx)].id;
  rx_.seq = e.seq;
  rx_.tx_ticks = e.tx_ticks;
  rx_.rx_ticks = e.rx_ticks;
  rx_.payload.clear();
  if (e.payload)
    for (int i = 0; i < e.payload->n; ++i)
      rx_.payload.emplace(e.payload->key[static_cast<std::size_t>(i)],
                          e.payload->value[static_cast<std::size_t>(i)]);
  if (scenario_.channel.report_power) {
    rx_.payload.emplace("rssi_dbm", static_cast<double>(e.rx_dbm));
    rx_.payload.emplace("fp_dbm", static_cast<double>(e.fp_dbm));
  }
  write_(Record{rx_});
}

}  // namespace uwb::sim
