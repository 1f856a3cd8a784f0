// The DTDoA tag pipeline of dtdoa.hpp (thesis 2.5.1, eqs. (2.35)-(2.46)).
//
// Stamps stay in ticks: the anchor-master and tag-master relations are ClockTracker fits, and
// every difference is taken modulo the counter, so wraps never reach the arithmetic. Master
// time is the reference (v_m = 1, as the thesis assumes in 2.5.2).
#include "uwb/sync/dtdoa.hpp"

#include "dtdoa_internal.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <new>
#include <stdexcept>
#include <unordered_map>

#include "uwb/core/check.hpp"
#include "uwb/core/constants.hpp"
#include "uwb/core/id_map.hpp"
#include "uwb/core/ticks.hpp"
#include "uwb/core/chi_square.hpp"
#include "uwb/solve/fixed_tdoa.hpp"
#include "uwb/solve/tdoa.hpp"

namespace uwb::sync {

namespace detail {

/// At most a capacity fixed when the tag is built, held inline up to N (else on the heap): a
/// tag's per-cycle arrays stay within its own state for the sites most have.
// (Named, not anonymous: DtdoaTag::Impl, which has linkage, holds two.)
template <class T, std::size_t N>
class InlineArray {
 public:
  InlineArray() = default;
  InlineArray(const InlineArray&) = delete;  // data_ may point into itself
  InlineArray& operator=(const InlineArray&) = delete;
  void set_capacity(std::size_t cap) {
    if (cap > N) heap_.resize(cap);
    data_ = cap > N ? heap_.data() : inline_;
  }
  T* data() noexcept { return data_; }
  const T* data() const noexcept { return data_; }
  std::size_t size() const noexcept { return n_; }
  bool empty() const noexcept { return n_ == 0; }
  void clear() noexcept { n_ = 0; }
  void resize(std::size_t n) noexcept { n_ = n; }  // within the capacity
  void push_back(const T& x) noexcept { data_[n_++] = x; }
  T& operator[](std::size_t i) noexcept { return data_[i]; }
  const T& operator[](std::size_t i) const noexcept { return data_[i]; }

 private:
  T* data_ = inline_;
  std::size_t n_ = 0;
  T inline_[N];
  std::vector<T> heap_;  // more than N
};

}  // namespace detail

namespace {

constexpr std::int64_t kNoCycle = -1;
/// Sites of up to this many anchors keep a tag's frame slots, arrivals and flight times in its
/// state itself (no pointer to follow per record); larger ones on the heap.
constexpr int kInlineAnchors = 8;

std::uint64_t resets(const ClockTracker& t) noexcept {
  return t.counters().jumps + t.counters().gaps;
}

}  // namespace

void DtdoaCounters::add(const DtdoaCounters& o) {
  frames += o.frames;
  cycles += o.cycles;
  differences += o.differences;
  fixes += o.fixes;
  too_few += o.too_few;
  no_sync += o.no_sync;
  no_master += o.no_master;
  unknown_sender += o.unknown_sender;
  duplicates += o.duplicates;
  stale += o.stale;
  clock_resets += o.clock_resets;
  rejected_fixes += o.rejected_fixes;
  rejected_status += o.rejected_status;
  rejected_residual += o.rejected_residual;
  rejected_pdop += o.rejected_pdop;
  rejected_height += o.rejected_height;
  rejected_speed += o.rejected_speed;
  inconsistent += o.inconsistent;
  cold_starts += o.cold_starts;
  track_gated += o.track_gated;
  track_reopened += o.track_reopened;
  track_restarts += o.track_restarts;
}

DtdoaFrame decode_frame(const RxRecord& r, const Site& site) { return decode_frame(r, site.find(r.tx)); }

namespace {

DtdoaFrame decode_general(const RxRecord& r, int tx_index);

/// decode_frame, inline where a record is routed (DtdoaEngine::push, DtdoaTag::push): a call
/// per record cost about 15 instructions of saved registers alone.
[[gnu::always_inline]] inline DtdoaFrame decode_inline(const RxRecord& r, int tx_index) {
  // An anchor's relay as the simulator and the readers produce it: exactly these five fields
  // (the payload is sorted by key). Checked in place: five 5-byte compares, no search; the
  // frame is then built in one go rather than zeroed first (about 20 instructions a record).
  if (r.payload.size() == 5) {
    const auto* kv = &*r.payload.begin();
    // Four bytes and one, in registers (GCC calls libc for a 5-byte memcmp).
    const auto is = [](const std::string& key, const char(&name)[6]) {
      if (key.size() != 5) return false;
      std::uint32_t a = 0, b = 0;
      std::memcpy(&a, key.data(), 4);
      std::memcpy(&b, name, 4);
      return a == b && key[4] == name[4];
    };
    if (is(kv[0].first, "m_rx1") && is(kv[1].first, "m_rx2") && is(kv[2].first, "m_seq") &&
        is(kv[3].first, "m_tx1") && is(kv[4].first, "m_tx2")) {
      const auto v = [&](int i) { return static_cast<std::int64_t>(kv[i].second); };
      return DtdoaFrame{.tx = tx_index, .t = r.t, .seq = r.seq, .tx_ticks = r.tx_ticks, .rx_ticks = r.rx_ticks,
                        .relay = true, .relay2 = true, .m_seq = v(2), .m_tx1 = v(3), .m_rx1 = v(0),
                        .m_tx2 = v(4), .m_rx2 = v(1)};
    }
  } else if (r.payload.empty()) {  // the master's frames, and any anchor's without a relay
    return DtdoaFrame{.tx = tx_index, .t = r.t, .seq = r.seq, .tx_ticks = r.tx_ticks, .rx_ticks = r.rx_ticks};
  }
  return decode_general(r, tx_index);
}

DtdoaFrame decode_general(const RxRecord& r, int tx_index) {
  DtdoaFrame f;
  f.tx = tx_index;
  f.t = r.t;
  f.seq = r.seq;
  f.tx_ticks = r.tx_ticks;
  f.rx_ticks = r.rx_ticks;
  // Anything else: one pass over the payload instead of a map lookup per field.
  unsigned have = 0;
  for (const auto& [key, value] : r.payload) {
    if (key.size() != 5 || key[0] != 'm' || key[1] != '_') continue;
    const std::string_view k(key.data() + 2, 3);
    const auto v = static_cast<std::int64_t>(value);
    if (k == "seq") f.m_seq = v, have |= 1u;
    else if (k == "tx1") f.m_tx1 = v, have |= 2u;
    else if (k == "rx1") f.m_rx1 = v, have |= 4u;
    else if (k == "tx2") f.m_tx2 = v, have |= 8u;
    else if (k == "rx2") f.m_rx2 = v, have |= 16u;
  }
  f.relay = (have & 7u) == 7u;
  f.relay2 = f.relay && (have & 24u) == 24u;
  return f;
}

}  // namespace

DtdoaFrame decode_frame(const RxRecord& r, int tx_index) { return decode_inline(r, tx_index); }

std::string DtdoaOptions::validate(const Site& site) const {
  const DtdoaOptions& o = *this;
  const auto rule = [](const std::string& field, const std::string& r) { return field + ": " + r; };
  if (!o.master.empty() && site.find(o.master) < 0) return rule("master", "not an anchor of the site ('" + o.master + "')");
  if (o.master.empty()) {
    int masters = 0;
    for (const Anchor& a : site.anchors) masters += a.role && *a.role == "master";
    if (masters != 1) return rule("master", "name it, or give exactly one site anchor role master");
  }
  if (!(o.sigma_m > 0 && std::isfinite(o.sigma_m))) return rule("sigma_m", "must be > 0");
  if (o.min_differences < 2) return rule("min_differences", "must be >= 2");
  if (!(o.max_speed_mps > 0)) return rule("max_speed_mps", "must be > 0");
  if (!(o.max_rms_residual > 0)) return rule("max_rms_residual", "must be > 0");
  if (!(o.max_pdop > 0)) return rule("max_pdop", "must be > 0");
  if (!(o.sigma_sync_bias_m >= 0 && std::isfinite(o.sigma_sync_bias_m))) return rule("sigma_sync_bias_m", "must be >= 0");
  if (!(o.sigma_bias_per_m >= 0 && std::isfinite(o.sigma_bias_per_m))) return rule("sigma_bias_per_m", "must be >= 0");
  if (!(o.consistency_alpha >= 0 && o.consistency_alpha < 1)) return rule("consistency_alpha", "must be in [0, 1)");
  if (!(o.min_sync_span_s >= 0)) return rule("min_sync_span_s", "must be >= 0");
  if (!(o.max_z_outside_m > 0)) return rule("max_z_outside_m", "must be > 0");
  if (const std::string e = o.solver.validate(); !e.empty()) return "solver." + e;
  if (o.track.enabled) {
    if (const std::string e = o.track.validate(); !e.empty()) return "track." + e;
  }
  for (const ClockTrackerOptions* c : {&o.anchor_sync, &o.tag_sync}) {
    if (c->bits != 40 && c->bits != 32) return rule("sync.bits", "must be 40 or 32");
    if (!(c->window_s >= 0) || !(c->jump_tol_ticks > 0) || !(c->max_gap_s > 0))
      return rule("sync", "window_s >= 0, jump_tol_ticks > 0 and max_gap_s > 0 required");
  }
  return "";
}

void validate(const DtdoaOptions& o, const Site& site) {
  if (const std::string e = o.validate(site); !e.empty()) throw std::invalid_argument(e);
}

DtdoaAnchorClocks::DtdoaAnchorClocks(std::size_t anchors, const ClockTrackerOptions& opts)
    : clocks_(anchors, ClockTracker(opts)), last_seq_(anchors, -1), memo_(anchors) {}

std::shared_ptr<DtdoaAnchorClocks> make_anchor_clocks(std::size_t anchors, const ClockTrackerOptions& opts) {
  return std::make_shared<DtdoaAnchorClocks>(anchors, opts);
}

std::uint64_t DtdoaAnchorClocks::fit(int k, const DtdoaFrame& f) {
  const auto i = static_cast<std::size_t>(k);
  last_seq_[i] = f.m_seq;
  memo_[i].tx = -1;
  ClockTracker& ck = clocks_[i];
  const std::uint64_t before = resets(ck);
  ck.add(f.m_tx1, f.m_rx1);
  if (f.relay2) ck.add(f.m_tx2, f.m_rx2);
  return resets(ck) - before;
}

namespace {
/// What a tag needs only within one call, kept per thread and shared by the tags of the thread
/// (a server's tags are many: a tag's own state should be what it must remember): the
/// fixed-size solvers, with the tag whose options they hold (by serial number: a tag's address
/// may be reused by a later one with other options), the last solve's linear model (a tag
/// takes it on a fix), the cycle's differences and the record path's fix.
struct TagScratch {
  solve::FixedTdoa<3> fixed3;
  solve::FixedTdoa<2> fixed2;
  std::uint64_t owner = 0;
  solve::FixedTdoaLinearization<> lin;
  std::vector<solve::FixedTdoaObs> obs;  // against the cycle's reference (grows once, then kept)
  DtdoaFix fix;  // close fills every field emit reads whenever it returns kFix
  // The consistency test's chi-square quantiles of 1 - alpha by degrees of freedom, for the
  // alpha asked last (a thread's tags share one table: one cache line, not one per tag).
  double gates_alpha = -1;
  std::array<double, solve::kFixedTdoaCapacity + 1> gates{};
  /// The test's threshold for `dof` degrees of freedom (infinity: no test, alpha 0 or dof 0).
  double gate(double alpha, std::size_t dof) {
    if (alpha != gates_alpha) {
      gates_alpha = alpha;
      for (std::size_t k = 0; k < gates.size(); ++k) gates[k] = quantile(alpha, k);
    }
    return dof < gates.size() ? gates[dof] : quantile(alpha, dof);
  }
  static double quantile(double alpha, std::size_t dof) {
    if (alpha <= 0 || dof == 0) return std::numeric_limits<double>::infinity();
    return chi_square_quantile(1 - alpha, static_cast<int>(dof));
  }
};
TagScratch& scratch() {
  thread_local TagScratch s;
  return s;
}
std::atomic<std::uint64_t> next_tag_serial{1};
}  // namespace

// Laid out by use, in cache lines: a server's tags are many, and each record of a broadcast goes
// to another tag's state, so what a record touches is the head (DtdoaHead), the line after it
// and its frame's slot; what a cycle's close touches follows; what is read rarely is last.
struct DtdoaTag::Impl : detail::DtdoaHead {
  // What the tag holds of one frame of the open cycle: it is held when its `open` equals the
  // tag's `opened` (a count of the cycles opened), so a new cycle drops the last one's frames
  // without clearing them.
  struct Heard {
    std::uint32_t open = 0;
    std::int64_t tx = 0, rx = 0;
    double t = 0;
  };
  using Slots = std::array<Heard, 2>;  // a node's two frames of a cycle: one cache line

  // Per frame, after the head.
  bool have(const Heard& h) const { return h.open == opened; }
  // The master's first-frame TX stamp of the open cycle, as an anchor relayed it.
  std::int64_t relayed_origin = 0, relayed_origin_cycle = kNoCycle;
  DtdoaAnchorClocks* clocks = nullptr;  // *anchor_clocks
  const DtdoaOptions& o;                // *opts_owner
  mutable DtdoaCounters c;              // (c.frames is the head's frames: counters())
  alignas(64) Slots heard_inline[kInlineAnchors];
  /// Anchor k's slots. A branch on the head's anchor count rather than an InlineArray's data
  /// pointer: that pointer would sit outside the head, one more line for every record.
  [[gnu::always_inline]] Slots& slots(std::size_t k) {
    if (n_anchors <= kInlineAnchors) [[likely]]
      return heard_inline[k];
    return heard_heap[k];
  }
  const Slots& slots(std::size_t k) const { return const_cast<Impl*>(this)->slots(k); }
  alignas(64) ClockTracker tag_clock;  // (the master's frames; its window of up to 64 pairs inline)

  // Per cycle.
  // Last accepted fix, for the speed gate and the solver's start.
  bool have_fix = false;
  int speed_rejects = 0;
  Vec3 last_p = Vec3::Zero();
  double last_t = 0;
  double last_cov_trace = 0;
  double var_frame_m2 = 0;  // sigma_m^2: one frame's arrival, and one clock fit pair's residual
  double var_sync_bias_m2 = 0;  // sigma_sync_bias_m^2
  double bias2_per_m2 = 0;      // sigma_bias_per_m^2
  double z_min = 0, z_max = 0;  // the anchors' height range
  std::ptrdiff_t diff_ref = -1;  // the reference in `arrivals` of the cycle closed last, or -1
  mutable bool diffs_built = true;
  std::uint64_t serial = next_tag_serial.fetch_add(1, std::memory_order_relaxed);
  bool dense_solver = false;  // the benchmark's side-by-side (DtdoaEngineAccess)
  const Site& site;
  detail::InlineArray<double, kInlineAnchors> tof_master_ticks;  // master-anchor flight, master ticks (2.34)
  struct Arrival {
    double reduced;  // master ticks
    double t;
    float var_m2;    // its variance (DtdoaOptions::sigma_m; a float keeps the entry 24 bytes)
    std::int16_t node;
    std::int8_t parts;
  };
  detail::InlineArray<Arrival, kInlineAnchors> arrivals;
  // The fixed-size solver's linear model at last_p (FixedTdoa::solve(Linearization)), for the
  // next cycle's first step; taken from TagScratch::lin when a fix is accepted.
  solve::FixedTdoaLinearization<> lin;

  // Rarely.
  std::vector<Slots> heard_heap;  // more anchors than kInlineAnchors
  std::shared_ptr<const Site> site_owner;  // shared by the tags of one DtdoaEngine
  std::shared_ptr<const DtdoaOptions> opts_owner;  // the same
  std::shared_ptr<DtdoaAnchorClocks> anchor_clocks;  // own, or shared with the engine's tags
  // Scratch, kept to avoid allocations per cycle.
  solve::TdoaProblem problem;
  // The same as the caller sees them (differences(), emit_tdoa), built from `arrivals` on
  // first use: most cycles' are never read (records without tdoa, or the fast path's fixes).
  mutable std::vector<DtdoaDifference> diffs;
  // The tracking filter (options track): in 3-D, or over x, y with the height known.
  std::unique_ptr<filter::FixTracker<3>> track3;
  std::unique_ptr<filter::FixTracker<2>> track2;

  const DtdoaCounters& counters() const noexcept {
    c.frames = frames;
    return c;
  }

  Impl(std::string id_, std::shared_ptr<const Site> s, std::shared_ptr<const DtdoaOptions> opts,
       std::shared_ptr<DtdoaAnchorClocks> shared)
      : o(*opts),
        tag_clock(opts->tag_sync),
        site(*s),
        site_owner(std::move(s)),
        opts_owner(std::move(opts)),
        anchor_clocks(std::move(shared)) {
    id = std::move(id_);
    validate(o, site);
    if (!o.master.empty()) {
      master = static_cast<std::int16_t>(site.find(o.master));
    } else {
      for (std::size_t i = 0; i < site.anchors.size(); ++i)
        if (site.anchors[i].role && *site.anchors[i].role == "master") master = static_cast<std::int16_t>(i);
    }
    const std::size_t n = site.anchors.size();
    const Vec3 pm = site.anchors[static_cast<std::size_t>(master)].p_world;
    tof_master_ticks.set_capacity(n);
    tof_master_ticks.resize(n);
    z_min = z_max = pm.z();
    for (const Anchor& a : site.anchors) {
      z_min = std::min(z_min, a.p_world.z());
      z_max = std::max(z_max, a.p_world.z());
    }
    for (std::size_t i = 0; i < n; ++i)
      tof_master_ticks[i] = (site.anchors[i].p_world - pm).norm() / kSpeedOfLight_mps / kDwTick_s;
    if (!anchor_clocks) anchor_clocks = std::make_shared<DtdoaAnchorClocks>(n, o.anchor_sync);
    UWB_CHECK(anchor_clocks->size() == n, "DtdoaTag: shared anchor clocks of another site");
    clocks = anchor_clocks.get();
    UWB_CHECK(n <= 32767, "DtdoaTag: more than 32767 site anchors");
    n_anchors = static_cast<std::int16_t>(n);
    if (n > kInlineAnchors) heard_heap.assign(n, {});
    var_frame_m2 = o.sigma_m * o.sigma_m;
    var_sync_bias_m2 = o.sigma_sync_bias_m * o.sigma_sync_bias_m;
    bias2_per_m2 = o.sigma_bias_per_m * o.sigma_bias_per_m;
    arrivals.set_capacity(n);
  }

  void feed_relay(int k, const DtdoaFrame& f) {
    if (!f.relay) return;
    if (f.m_seq == 2 * cycle) {
      relayed_origin = f.m_tx1;
      relayed_origin_cycle = cycle;
    }
    if (const std::uint64_t r = clocks->feed(k, f)) c.clock_resets += r;
  }

  /// Takes one frame; a frame of a later cycle first closes the open one into `fix`.
  DtdoaEvent push(const DtdoaFrame& f, DtdoaFix& fix) {
    return push_impl(f, [&]() -> DtdoaFix& { return fix; });
  }
  /// push with the fix's storage named only when a cycle closes (fix_of()).
  template <class FixOf>
  [[gnu::always_inline]] DtdoaEvent push_impl(const DtdoaFrame& f, FixOf&& fix_of) {
    ++frames;
    DtdoaEvent ev = DtdoaEvent::kNone;
    const int k = f.tx;
    if (k < 0 || k >= n_anchors) {
      ++c.unknown_sender;
      return ev;
    }
    if (f.seq < 0) {
      ++c.stale;
      return ev;
    }
    const std::int64_t cyc = f.seq / 2;
    const int part = static_cast<int>(f.seq % 2);
    if (cycle != kNoCycle && cyc < cycle) {
      ++c.stale;
      return ev;
    }
    if (cycle != kNoCycle && cyc > cycle) ev = close(fix_of());
    if (cycle == kNoCycle || cyc > cycle) {
      cycle = cyc;
      if (++opened == 0) [[unlikely]] {  // wrapped: the slots' stamps could match again
        for (std::size_t a = 0; a < static_cast<std::size_t>(n_anchors); ++a) slots(a) = Slots{};
        opened = 1;
      }
    }
    Heard& h = slots(static_cast<std::size_t>(k))[static_cast<std::size_t>(part)];
    if (have(h)) {
      ++c.duplicates;
      return ev;
    }
    h = Heard{opened, f.tx_ticks, f.rx_ticks, f.t};
    if (k == master) {
      const std::uint64_t before = resets(tag_clock);
      tag_clock.add(f.tx_ticks, f.rx_ticks);  // the tag's rate against the master, (2.42)
      if (const std::uint64_t r = resets(tag_clock) - before) c.clock_resets += r;
    } else {
      feed_relay(k, f);
    }
    return ev;
  }

  /// The record path of push.
  [[gnu::always_inline]] void push(const DtdoaFrame& f, std::vector<Record>& out) {
    DtdoaFix* fix = nullptr;  // the thread's scratch, when a cycle closes (most frames close none)
    const DtdoaEvent ev = push_impl(f, [&]() -> DtdoaFix& { return *(fix = &scratch().fix); });
    if (ev != DtdoaEvent::kNone) emit(ev, *fix, out);
  }
  /// The same from an rx record sent by site anchor `tx_index` (DtdoaEngine's one call).
  /// Inline in DtdoaEngine::push (a call per record costs its saved registers).
  [[gnu::always_inline]] void push(const RxRecord& r, int tx_index, std::vector<Record>& out) {
    push(decode_inline(r, tx_index), out);
  }

  /// A clock fit's pair variance [m^2] as its residuals show it (ClockTracker::residual_var),
  /// once it has kMinResiduals of them and DtdoaOptions::measured_sigma; else `prior`.
  /// Never below the quantisation of a pair's two stamps, 2 tick^2 / 12: without jitter to
  /// dither them, floored stamps of two steady clocks follow the line so closely that the
  /// residuals understate what an arrival's stamps carry.
  double measured_var_m2(const ClockTracker& ck, double prior) const {
    if (!o.measured_sigma || ck.residual_count() < kMinResiduals) return prior;
    return std::max(ck.residual_var_ticks2(), kQuantisationVar_ticks2) * (kDwTick_m * kDwTick_m);
  }
  static constexpr int kMinResiduals = 16;
  static constexpr double kQuantisationVar_ticks2 = 2.0 / 12.0;


  /// The differences of the cycle closed last, as close() took them into `obs` (the same
  /// arithmetic, so the same values), with each pair's sigma.
  const std::vector<DtdoaDifference>& differences() const noexcept {
    if (!diffs_built) {
      diffs.clear();
      diffs.reserve(static_cast<std::size_t>(n_anchors));  // once: every anchor
      if (diff_ref >= 0) {
        const Arrival& r = arrivals[static_cast<std::size_t>(diff_ref)];
        for (std::size_t a = 0; a < arrivals.size(); ++a) {
          if (static_cast<std::ptrdiff_t>(a) == diff_ref) continue;
          const Arrival& x = arrivals[a];
          diffs.push_back({x.t, r.node, x.node, (x.reduced - r.reduced) * kDwTick_m, std::sqrt(static_cast<double>(x.var_m2) + r.var_m2)});
        }
      }
      diffs_built = true;
    }
    return diffs;
  }

  /// PDoP relative to one arrival's sigma (thesis eq. (3.8) for the correlated differences),
  /// from the trace of a fix's covariance: the fix's and the max_pdop gate's.
  double pdop_of(double cov_trace) const { return std::sqrt(std::max(0.0, cov_trace)) / o.sigma_m; }

  /// A solve's outcome (solve()).
  struct Solved {
    Vec3 p_world = Vec3::Zero();
    Mat3 cov = Mat3::Zero();
    double cost = 0;
    int iterations = 0;
    SolveStatus status = SolveStatus::kInvalidInput;
    const solve::FixedTdoaLinearization<>* lin = nullptr;  // FixedTdoa's, valid or not; else null
  };

  /// Closes the open cycle into `fix` and `diffs` (the fast path; the record path wraps it), in
  /// named steps: the cycle's arrivals, the reference, the differences against it, the solve,
  /// the gates, and the accepted fix's bookkeeping and tracking.
  DtdoaEvent close(DtdoaFix& fix) {
    if (cycle == kNoCycle) return DtdoaEvent::kNone;
    ++c.cycles;
    diff_ref = -1;  // no differences until the arrivals below are in
    diffs_built = false;
    double t_fix = 0;
    const bool timed = gather_arrivals(t_fix);
    cycle = kNoCycle;
    if (!timed || arrivals.empty()) return DtdoaEvent::kCycle;
    const std::size_t ref = choose_reference();
    TagScratch& sc = scratch();
    form_differences(ref, sc.obs);
    if (static_cast<int>(sc.obs.size()) < std::max(o.min_differences, o.solver.dim)) {
      ++c.too_few;
      return DtdoaEvent::kCycle;
    }
    Solved res;
    Verdict v = solve_and_grade(arrivals[ref], sc, res);
    speed_gate(res, v, t_fix);
    if (v.grade == Grade::kRejected) {
      ++c.rejected_fixes;
      count_rejection(v.why);
      return DtdoaEvent::kCycle;
    }
    ++c.fixes;
    fill_fix(res, t_fix, sc.obs.size(), fix);
    if (v.grade == Grade::kFlagged) {
      // Flagged: written, but neither the start of the next solve, nor the speed gate's last
      // fix, nor a measurement of the tracking filter.
      ++c.inconsistent;
      fix.status = SolveStatus::kInconsistent;
      fix.tracked = false;
      return DtdoaEvent::kFix;
    }
    accept(res, t_fix, fix);
    return DtdoaEvent::kFix;
  }

  /// Step 1, the cycle's arrivals: every node heard gives a "reduced arrival" with its variance
  /// (into `arrivals`), and t_fix is the cycle's first frame. False when the cycle cannot be
  /// put in master time (no origin, or the tag's own clock fit still warming up).
  bool gather_arrivals(double& t_fix) {
    const auto n = static_cast<std::size_t>(n_anchors);
    const auto& hm = slots(static_cast<std::size_t>(master));
    if (!have(hm[0]) && !have(hm[1])) ++c.no_master;  // counted; an anchor becomes the reference
    // A master-time origin for the cycle: the master's TX stamp as heard, else as relayed.
    std::int64_t origin = 0;
    if (have(hm[0]) || have(hm[1])) {
      origin = have(hm[0]) ? hm[0].tx : hm[1].tx;
    } else if (relayed_origin_cycle == cycle) {
      origin = relayed_origin;
    } else {
      return false;  // nothing ties this cycle to master time
    }
    if (!tag_clock.ready() || tag_clock.span_s() < o.min_sync_span_s) {
      ++c.no_sync;  // the tag's own clock fit is still warming up
      return false;
    }
    const double inv_v_tag = 1.0 / tag_clock.rate();
    const double rate_factor = tag_clock.rate_factor_per_tick2();
    // One frame's arrival variance (DtdoaOptions::sigma_m), as the tag's own fit measures it
    // once it has (measured_sigma).
    const double var_frame = measured_var_m2(tag_clock, var_frame_m2);
    const int bits = o.tag_sync.bits;
    // Every node heard gives a "reduced arrival": the tag's RX interval (in master time, eq.
    // (2.42)) from a base frame of the cycle minus the node's TX time in master time since the
    // origin (master: its stamp; anchor: (2.40) plus the known master-anchor flight). The
    // difference of two nodes' reduced arrivals is (2.46): their range difference / c, the
    // protocol interval g* of (2.44) removed. Both frames of a node are averaged.
    std::int64_t base = 0;
    bool have_base = false;
    arrivals.clear();
    t_fix = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const auto& hk = slots(k);
      if (!have(hk[0]) && !have(hk[1])) continue;
      const bool is_master = static_cast<int>(k) == master;
      const ClockTracker& ck = (*anchor_clocks)[k];
      if (!is_master && (!ck.ready() || ck.span_s() < o.min_sync_span_s)) {
        ++c.no_sync;
        continue;
      }
      double sum = 0, interval = 0;
      int parts = 0;
      for (std::size_t p = 0; p < 2; ++p) {
        if (!have(hk[p])) continue;
        if (!have_base) {
          base = hk[p].rx;
          have_base = true;
          t_fix = hk[p].t;
        }
        t_fix = std::min(t_fix, hk[p].t);  // the fix is stamped at the cycle's first frame
        const double rx = static_cast<double>(signed_tick_diff(hk[p].rx, base, bits)) * inv_v_tag;
        const double tx = is_master ? static_cast<double>(signed_tick_diff(hk[p].tx, origin, bits))
                                    : ck.remote_since(origin, hk[p].tx) + tof_master_ticks[k];
        sum += rx - tx;
        interval += rx;
        ++parts;
      }
      // The arrival's variance (DtdoaOptions::sigma_m): its frames' stamps and receptions,
      // averaged; the anchor fit's prediction at its TX (one error for both frames, (2.40));
      // the tag rate's error over the RX interval from the base frame ((2.42), (2.44)).
      const double inv_parts = parts == 2 ? 0.5 : 1.0;
      interval *= inv_parts;
      double var = var_frame * (inv_parts + interval * interval * rate_factor);
      // The channel's bias that grows with distance: the tag's reception (at the last fix) and
      // the anchor's of the master's frames (at their known distance).
      if (have_fix) var += bias2_per_m2 * (last_p - site.anchors[k].p_world).squaredNorm();
      if (is_master) var += var_sync_bias_m2;  // every anchor's common sync bias, as the master's
      else {
        const double d_km = tof_master_ticks[k] * kDwTick_m;
        var += bias2_per_m2 * d_km * d_km;
      }
      if (!is_master)
        var += measured_var_m2(ck, var_frame) * clocks->prediction_factor(k, have(hk[0]) ? hk[0].tx : hk[1].tx);
      arrivals.push_back({sum * inv_parts, have(hk[0]) ? hk[0].t : hk[1].t, static_cast<float>(var),
                          static_cast<std::int16_t>(k), static_cast<std::int8_t>(parts)});
    }
    return true;
  }

  /// Step 2, the reference: the master when heard, else the anchor heard in both frames first.
  std::size_t choose_reference() const {
    std::size_t ref = 0;
    for (std::size_t a = 0; a < arrivals.size(); ++a) {
      if (arrivals[a].node == master) {
        ref = a;
        break;
      }
      if (arrivals[a].parts > arrivals[ref].parts) ref = a;
    }
    return ref;
  }

  /// Step 3, the differences of eq. (2.46) against the reference, with each node's sigma, into
  /// `obs` (differences() builds the caller's view from the same arrivals on demand).
  void form_differences(std::size_t ref, std::vector<solve::FixedTdoaObs>& obs) {
    const Arrival& r = arrivals[ref];
    obs.clear();
    for (std::size_t a = 0; a < arrivals.size(); ++a) {
      if (a == ref) continue;
      const Arrival& x = arrivals[a];
      const double ddiff = (x.reduced - r.reduced) * kDwTick_m;  // d(tag, x) - d(tag, ref)
      ++c.differences;
      const double sx = std::sqrt(static_cast<double>(x.var_m2));
      obs.push_back({site.anchors[static_cast<std::size_t>(x.node)].p_world, ddiff, sx});
    }
    diff_ref = static_cast<std::ptrdiff_t>(ref);
  }

  /// A fix's grade by the gates, and for a rejected one the gate that rejected it.
  enum class Grade : unsigned char { kRejected, kFlagged, kOk };
  struct Verdict {
    Grade grade = Grade::kRejected;
    DtdoaReject why = DtdoaReject::kStatus;
  };

  /// Step 4, the solve: from the last fix (a Newton step or two, the first one predicted by its
  /// linear model), and when that fails the gates, again from the closed form (the warm start
  /// can sit in the wrong basin: a wrong fix taken, the tag moved on); the better graded is
  /// kept in `res`.
  Verdict solve_and_grade(const Arrival& r, TagScratch& sc, Solved& res) {
    const Vec3& p_ref = site.anchors[static_cast<std::size_t>(r.node)].p_world;
    const double sigma_ref = std::sqrt(static_cast<double>(r.var_m2));
    const Vec3* start = have_fix ? &last_p : nullptr;
    res = solve(p_ref, sigma_ref, start, sc);
    Verdict v = grade(res, sc);
    if (v.grade != Grade::kOk && start) {
      Solved cold = solve(p_ref, sigma_ref, nullptr, sc);
      if (const Verdict vc = grade(cold, sc); vc.grade > v.grade) {
        res = cold;
        v = vc;
        ++c.cold_starts;
      }
    }
    return v;
  }

  /// Step 5a, the gates of one solve: rejected on the solver's status, the whitened RMS
  /// residual, the PDoP, (3-D) the height outside the anchors' span (the mirror branch under a
  /// flat array); flagged by the consistency test (the whitened residual chi-square above its
  /// quantile at consistency_alpha, obs.size() - dim degrees of freedom); else ok.
  Verdict grade(const Solved& x, TagScratch& sc) const {
    Verdict g;
    const std::size_t m = sc.obs.size();
    const double rms = std::sqrt(x.cost / static_cast<double>(m));
    if (x.status != SolveStatus::kOk) g.why = DtdoaReject::kStatus;
    else if (rms > o.max_rms_residual) g.why = DtdoaReject::kResidual;
    else if (pdop_of(x.cov.trace()) > o.max_pdop) g.why = DtdoaReject::kPdop;  // (a kOk covariance is finite)
    else if (o.solver.dim == 3 && (x.p_world.z() < z_min - o.max_z_outside_m || x.p_world.z() > z_max + o.max_z_outside_m))
      g.why = DtdoaReject::kHeight;
    else
      g.grade = x.cost > sc.gate(o.consistency_alpha, m - static_cast<std::size_t>(o.solver.dim)) ? Grade::kFlagged : Grade::kOk;
    return g;
  }

  /// Step 5b, the speed gate: a fix farther from the last than max_speed allows, plus four
  /// sigma of the two fixes' own noise, is rejected; three ok ones in a row mean the track
  /// itself was wrong.
  void speed_gate(const Solved& res, Verdict& v, double t_fix) {
    if (v.grade == Grade::kRejected || !have_fix || !(t_fix > last_t)) return;
    const double allowed = o.max_speed_mps * (t_fix - last_t) + 4 * std::sqrt(res.cov.trace() + last_cov_trace);
    if ((res.p_world - last_p).norm() > allowed && (v.grade == Grade::kFlagged || ++speed_rejects < 3)) {
      v.grade = Grade::kRejected;
      v.why = DtdoaReject::kSpeed;
    }
  }

  void count_rejection(DtdoaReject why) {
    switch (why) {
      case DtdoaReject::kStatus: ++c.rejected_status; break;
      case DtdoaReject::kResidual: ++c.rejected_residual; break;
      case DtdoaReject::kPdop: ++c.rejected_pdop; break;
      case DtdoaReject::kHeight: ++c.rejected_height; break;
      case DtdoaReject::kSpeed: ++c.rejected_speed; break;
    }
  }

  /// The fix's fields from a graded solve.
  void fill_fix(const Solved& res, double t_fix, std::size_t n_used, DtdoaFix& fix) const {
    fix.t = t_fix;
    fix.p_world = res.p_world;
    fix.cov = res.cov;
    fix.n_used = static_cast<int>(n_used);
    fix.iterations = res.iterations;
    fix.pdop = pdop_of(res.cov.trace());
  }

  /// Step 6, an ok fix: the tag's last fix (start and speed gate of the next cycle, with the
  /// solve's linear model), and the tracking filter's update.
  void accept(const Solved& res, double t_fix, DtdoaFix& fix) {
    fix.status = res.status;
    speed_rejects = 0;
    have_fix = true;
    if (res.lin && res.lin->valid) lin.assign(*res.lin);  // the accepted solve's (the last one run)
    else lin.valid = false;
    last_p = res.p_world;
    last_t = t_fix;
    last_cov_trace = res.cov.trace();
    if (o.track.enabled) {
      if (o.solver.dim == 3) track<3>(track3, fix);
      else track<2>(track2, fix);
    }
  }

  /// The tracking filter's step for one accepted fix (filter::FixTracker); its counters are
  /// the tag's track_* counters.
  template <int D>
  void track(std::unique_ptr<filter::FixTracker<D>>& tracker, DtdoaFix& fix) {
    if (!tracker) tracker = std::make_unique<filter::FixTracker<D>>(o.track);
    const filter::FixTrackerCounters before = tracker->counters();
    const auto e = tracker->push(fix.t, fix.p_world.head<D>(), fix.cov.topLeftCorner<D, D>());
    const filter::FixTrackerCounters& after = tracker->counters();
    c.track_gated += after.gated - before.gated;
    c.track_reopened += after.reopened - before.reopened;
    c.track_restarts += after.restarts - before.restarts;
    fix.tracked = true;
    fix.track_status = e.status;
    fix.p_track = fix.p_world;  // 2-D: z stays the known height
    fix.p_track.head<D>() = e.p;
    fix.cov_track.setZero();
    fix.cov_track.topLeftCorner<D, D>() = e.cov;
    fix.v_track.setZero();
    fix.v_track.head<D>() = e.v;
  }


  /// The cycle's differences (sc.obs, against the reference at p_ref) through the shared TDoA
  /// solver: FixedTdoa straight from obs (no TdoaProblem, nothing allocated), or
  /// solve_tdoa_general for the benchmark's side-by-side and for more than it holds. From the
  /// last fix (start), FixedTdoa starts with the step its linear model (lin) predicts; the
  /// solve's own is left in the thread's scratch (Solved::lin).
  Solved solve(const Vec3& p_ref, double sigma_ref, const Vec3* start, TagScratch& sc) {
    Solved out;
    const std::vector<solve::FixedTdoaObs>& obs = sc.obs;
    const auto fixed = [&](auto& solver) {
      sc.lin.valid = false;
      out.lin = &sc.lin;
      out.status = solver.load(p_ref, sigma_ref, obs);  // options set once, in the constructor
      if (out.status != SolveStatus::kOk) return;
      const auto sol = start && lin.valid ? solver.solve(lin, &sc.lin) : solver.solve(start, &sc.lin);
      out.p_world = solver.to_world(sol.p);
      out.cov.setZero();
      out.cov.topLeftCorner(sol.cov.rows(), sol.cov.cols()) = sol.cov;
      out.cost = sol.cost;
      out.iterations = sol.iterations;
      out.status = sol.status;
    };
    if (!dense_solver && static_cast<int>(obs.size()) <= solve::kFixedTdoaCapacity) {
      // The solver is scratch (loaded and solved within this call): TagScratch.
      if (sc.owner != serial) {
        const SolveStatus st = o.solver.dim == 3 ? sc.fixed3.set_options(o.solver) : sc.fixed2.set_options(o.solver);
        UWB_CHECK(st == SolveStatus::kOk, "DtdoaTag: solver options validated in the constructor");
        sc.owner = serial;
      }
      if (o.solver.dim == 3) fixed(sc.fixed3);
      else fixed(sc.fixed2);
      return out;
    }
    problem.anchors.clear();
    problem.pairs.clear();
    problem.anchor_sigma_m.clear();
    problem.anchors.push_back(p_ref);
    problem.anchor_sigma_m.push_back(sigma_ref);
    for (const solve::FixedTdoaObs& x : obs) {
      problem.anchors.push_back(x.anchor);
      problem.anchor_sigma_m.push_back(x.sigma_m);
      problem.pairs.push_back({0, static_cast<int>(problem.anchors.size() - 1), x.ddiff_m});
    }
    const solve::Result res = solve::solve_tdoa_general(problem, o.solver, start);
    out.p_world = res.p_world;
    out.cov = res.cov;
    out.cost = res.cost;
    out.iterations = res.iterations;
    out.status = res.status;
    return out;
  }

  /// The record path of close.
  void close(std::vector<Record>& out) {
    DtdoaFix& fix = scratch().fix;
    emit(close(fix), fix, out);
  }

  /// A closed cycle as records: its tdoa records (emit_tdoa) and its position record.
  void emit(DtdoaEvent ev, const DtdoaFix& fix, std::vector<Record>& out) const {
    if (ev == DtdoaEvent::kNone) return;
    if (o.emit_tdoa) {
      for (const DtdoaDifference& d : differences()) {
        TdoaRecord tr;
        tr.t = d.t;
        tr.tag = id;
        tr.anchor_a = site.anchors[static_cast<std::size_t>(d.anchor_a)].id;
        tr.anchor_b = site.anchors[static_cast<std::size_t>(d.anchor_b)].id;
        tr.ddiff_m = d.ddiff_m;
        tr.sigma_m = d.sigma_m;
        out.emplace_back(std::move(tr));
      }
    }
    if (ev != DtdoaEvent::kFix) return;
    // Built in place: a PositionRecord moved into the variant costs its two strings again.
    auto& pr = std::get<PositionRecord>(out.emplace_back(std::in_place_type<PositionRecord>));
    pr.t = fix.t;
    pr.id = id;
    const Vec3& p = fix.tracked ? fix.p_track : fix.p_world;  // with tracking: the filter's
    pr.x = p.x();
    pr.y = p.y();
    pr.z = p.z();
    pr.cov = pack_cov(fix.tracked ? fix.cov_track : fix.cov);
    pr.status = std::string(to_string(fix.status));
    pr.n_used = fix.n_used;
    pr.pdop = fix.pdop;
  }
};

DtdoaTag::DtdoaTag(std::string id, const Site& site, const DtdoaOptions& opts,
                   std::shared_ptr<DtdoaAnchorClocks> anchor_clocks)
    : DtdoaTag(std::move(id), std::make_shared<const Site>(site), opts, std::move(anchor_clocks)) {}
DtdoaTag::DtdoaTag(std::string id, std::shared_ptr<const Site> site, const DtdoaOptions& opts,
                   std::shared_ptr<DtdoaAnchorClocks> anchor_clocks)
    : DtdoaTag(std::move(id), std::move(site), std::make_shared<const DtdoaOptions>(opts), std::move(anchor_clocks)) {}
DtdoaTag::DtdoaTag(std::string id, std::shared_ptr<const Site> site, std::shared_ptr<const DtdoaOptions> opts,
                   std::shared_ptr<DtdoaAnchorClocks> anchor_clocks)
    : impl_(new Impl(std::move(id), std::move(site), opts ? std::move(opts) : std::make_shared<const DtdoaOptions>(),
                     std::move(anchor_clocks)),
            ImplDelete{true}) {}
DtdoaTag::DtdoaTag(std::string id, std::shared_ptr<const Site> site, std::shared_ptr<const DtdoaOptions> opts,
                   std::shared_ptr<DtdoaAnchorClocks> anchor_clocks, detail::TagArena& arena)
    // (a constructor that throws leaves its slot unused)
    : impl_(new (arena.take(sizeof(Impl))) Impl(std::move(id), std::move(site), std::move(opts), std::move(anchor_clocks)),
            ImplDelete{false}) {}
void DtdoaTag::ImplDelete::operator()(Impl* p) const noexcept {
  if (owned) delete p;
  else p->~Impl();
}
DtdoaTag::~DtdoaTag() = default;
DtdoaTag::DtdoaTag(DtdoaTag&&) noexcept = default;
DtdoaTag& DtdoaTag::operator=(DtdoaTag&&) noexcept = default;
void DtdoaTag::push(const RxRecord& r, std::vector<Record>& out) { impl_->push(r, impl_->site.find(r.tx), out); }
void DtdoaTag::push(const DtdoaFrame& f, std::vector<Record>& out) { impl_->push(f, out); }
void DtdoaTag::flush(std::vector<Record>& out) { impl_->close(out); }
DtdoaEvent DtdoaTag::push(const DtdoaFrame& f, DtdoaFix& fix) { return impl_->push(f, fix); }
DtdoaEvent DtdoaTag::flush(DtdoaFix& fix) { return impl_->close(fix); }
std::span<const DtdoaDifference> DtdoaTag::differences() const noexcept { return impl_->differences(); }
const DtdoaCounters& DtdoaTag::counters() const noexcept { return impl_->counters(); }
const std::string& DtdoaTag::id() const noexcept { return impl_->id; }

namespace detail {

void TagArena::Free::operator()(std::byte* p) const noexcept { ::operator delete(p, std::align_val_t{64}); }

void* TagArena::take(std::size_t bytes) {
  constexpr std::size_t kFirst = std::size_t{64} << 10, kMax = std::size_t{16} << 20;
  const std::size_t stride = (bytes + 63) / 64 * 64;
  if (chunks_.empty() || used_ + stride > chunks_.back().size) {
    const std::size_t size = std::max(stride, chunks_.empty() ? kFirst : std::min(2 * chunks_.back().size, kMax));
    Chunk c{std::unique_ptr<std::byte, Free>(static_cast<std::byte*>(::operator new(size, std::align_val_t{64}))), size};
    chunks_.push_back(std::move(c));
    used_ = 0;
  }
  void* p = chunks_.back().data.get() + used_;
  used_ += stride;
  return p;
}

std::size_t TagArena::chunk_bytes() const noexcept {
  std::size_t n = 0;
  for (const Chunk& c : chunks_) n += c.size;
  return n;
}

}  // namespace detail

// The engine's state: the tags (in its arena) and the per-record routing by receiver id.
struct DtdoaEngine::Impl {
  Impl(const Site& site, DtdoaOptions opts)
      : site_(std::make_shared<const Site>(site)), opts_(std::make_shared<const DtdoaOptions>(std::move(opts))) {
    validate(*opts_, *site_);
    for (const Anchor& a : site_->anchors) {  // what anchors hear: not ours
      if (route_.contains(a.id)) continue;
      auto& r = *anchor_routes_.emplace_back(std::make_unique<Route>());
      r.id = a.id;  // n_anchors 0: not a tag
      route_.emplace(a.id, &r);
    }
    anchor_clocks_ = make_anchor_clocks(site_->anchors.size(), opts_->anchor_sync);
  }

  std::shared_ptr<const Site> site_;  // shared with every tag
  std::shared_ptr<const DtdoaOptions> opts_;  // the same
  detail::TagArena arena_;  // the tags' state (before tags_: destroyed after them)
  std::map<std::string, DtdoaTag, std::less<>> tags_;  // ordered: flush and per_tag by id
  std::shared_ptr<DtdoaAnchorClocks> anchor_clocks_;   // shared by every tag
  bool dense_solver_ = false;  // DtdoaEngineAccess::use_dense_solver
  // The per-record routing by receiver id: a tag's pipeline, or null for a site anchor (map
  // nodes do not move). Each entry remembers the receiver whose record followed its own last
  // time: a stream repeats its order (every tag hears one broadcast after another, or each
  // tag's records come in a burst), so the next receiver is nearly always the one
  // remembered, or the same, and a comparison of a few bytes replaces the hash lookup.
  // A route is a receiver's DtdoaHead: a tag's (the first line of its state) or a site
  // anchor's (anchor_routes_); DtdoaHead::next is the remembered order.
  using Route = detail::DtdoaHead;
  std::unordered_map<std::string, Route*, IdHash, IdEq> route_;
  std::vector<std::unique_ptr<Route>> anchor_routes_;
  Route* last_route_ = nullptr;  // the receiver of the last rx record
  std::string last_tx_;        // the sender of the last record routed ...
  int last_tx_index_ = -1;     // ... and its site index

  /// The remembered order, else the map (route_lookup).
  Route& route(const std::string& rx) {
    Route* const last = last_route_;
    if (last) {
      if (last->next && IdEq::same(last->next->id, rx)) return *(last_route_ = last->next);
      if (IdEq::same(last->id, rx)) return *last;
    }
    return route_lookup(rx);
  }

  Route& route_lookup(const std::string& rx) {
    auto it = route_.find(rx);  // a receiver out of the remembered order, or a new one
    if (it == route_.end()) {
      DtdoaTag& tag = tags_.emplace(rx, DtdoaTag(rx, site_, opts_, anchor_clocks_, arena_)).first->second;
      tag.impl_->dense_solver = dense_solver_;
      it = route_.emplace(rx, tag.impl_.get()).first;
    }
    if (last_route_) last_route_->next = it->second;
    return *(last_route_ = it->second);
  }

  void push(const Record& r, std::vector<Record>& out) {
    const auto* rx = std::get_if<RxRecord>(&r);
    if (!rx) return;
    Route& route = this->route(rx->rx);
    if (route.n_anchors == 0) return;  // a site anchor's: only what tags hear
    // Every tag hears the same broadcast, so consecutive records mostly share their sender.
    if (!IdEq::same(rx->tx, last_tx_)) {
      last_tx_ = rx->tx;
      last_tx_index_ = site_->find(rx->tx);
    }
    DtdoaTag::Impl& tag = static_cast<DtdoaTag::Impl&>(route);
    tag.push(*rx, last_tx_index_, out);
  }
};

DtdoaEngine::DtdoaEngine(const Site& site, DtdoaOptions opts) : impl_(std::make_unique<Impl>(site, std::move(opts))) {}
DtdoaEngine::~DtdoaEngine() = default;
DtdoaEngine::DtdoaEngine(DtdoaEngine&&) noexcept = default;
DtdoaEngine& DtdoaEngine::operator=(DtdoaEngine&&) noexcept = default;

void DtdoaEngine::push(const Record& r, std::vector<Record>& out) { impl_->push(r, out); }

void DtdoaEngine::flush(std::vector<Record>& out) {
  for (auto& [id, tag] : impl_->tags_) tag.flush(out);
}

std::size_t DtdoaEngine::tag_count() const noexcept { return impl_->tags_.size(); }

DtdoaCounters DtdoaEngine::totals() const {
  DtdoaCounters t;
  for (const auto& [id, tag] : impl_->tags_) t.add(tag.counters());
  return t;
}

std::map<std::string, DtdoaCounters> DtdoaEngine::per_tag() const {
  std::map<std::string, DtdoaCounters> m;
  for (const auto& [id, tag] : impl_->tags_) m[id] = tag.counters();
  return m;
}

void detail::DtdoaEngineAccess::use_dense_solver(DtdoaEngine& engine) { engine.impl_->dense_solver_ = true; }

}  // namespace uwb::sync
