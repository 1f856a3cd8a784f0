// Private to uwb::sync (src/sync/dtdoa.cpp, its tests and the benchmark): the speed machinery
// of the DTDoA pipeline of uwb/sync/dtdoa.hpp, which the public header does not show. The
// anchor clock fits with their routing memo (DtdoaAnchorClocks), the cache-line head every record
// touches (DtdoaHead), the arena a DtdoaEngine keeps its tags in (TagArena), and the
// benchmark's access to an engine's solver choice (DtdoaEngineAccess). Why each is laid out as
// it is: docs/dev/dtdoa-speed-log.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "uwb/sync/clock_tracker.hpp"
#include "uwb/sync/dtdoa.hpp"

namespace uwb::sync {

/// The anchor-master clock fits (dtdoa.hpp): one ClockTracker per site anchor, with the
/// relay last fitted per anchor (a relay every tag of an engine hears is fitted once) and the
/// last prediction factor asked per anchor (every tag of an engine asks it for the same frame).
class DtdoaAnchorClocks {
 public:
  DtdoaAnchorClocks(std::size_t anchors, const ClockTrackerOptions& opts);
  /// Fits the relayed pairs of frame f from anchor k (a relay already fitted is skipped);
  /// returns the clock resets (jumps, gaps) it caused.
  std::uint64_t feed(int k, const DtdoaFrame& f) {
    // Inline: the tags of an engine all hear each relay, and all but the first skip it here.
    if (!f.relay || f.m_seq == last_seq_[static_cast<std::size_t>(k)]) return 0;
    return fit(k, f);
  }
  const ClockTracker& operator[](std::size_t k) const { return clocks_[k]; }
  std::size_t size() const noexcept { return clocks_.size(); }
  /// clocks_[k].prediction_factor(tx_ticks), kept for the last TX stamp asked until the next
  /// relay changes the fit: every tag of an engine hears the same frame, so one computes it.
  double prediction_factor(std::size_t k, std::int64_t tx_ticks) {
    Memo& m = memo_[k];
    if (m.tx != tx_ticks) {
      m.tx = tx_ticks;
      m.factor = clocks_[k].prediction_factor(tx_ticks);
    }
    return m.factor;
  }

 private:
  std::uint64_t fit(int k, const DtdoaFrame& f);  // a relay not fitted yet
  std::vector<ClockTracker> clocks_;
  std::vector<std::int64_t> last_seq_;
  struct Memo {
    std::int64_t tx = -1;  // -1: none (a fit changed since)
    double factor = 0;
  };
  std::vector<Memo> memo_;
};

namespace detail {

/// What every record a receiver hears reads and writes, in one cache line: first in a tag's
/// state (DtdoaTag::Impl derives from it), and all of a site anchor's route in a DtdoaEngine.
/// A server's tags are many and each record of a broadcast goes to another one, so the
/// engine's routing and a frame's bookkeeping touch this line and the frame's own slot only.
struct alignas(64) DtdoaHead {
  std::string id;                 ///< the receiver
  DtdoaHead* next = nullptr;      ///< (DtdoaEngine) whose record followed this one's last time
  std::int64_t cycle = -1;        ///< the open cycle (-1: none)
  std::uint64_t frames = 0;       ///< DtdoaCounters::frames
  std::uint32_t opened = 1;       ///< cycles opened, from 1 (a frame slot of an older one is stale)
  std::int16_t n_anchors = 0;     ///< the site's anchors; 0: a site anchor's route
  std::int16_t master = -1;       ///< the master's site index
};
static_assert(sizeof(DtdoaHead) == 64, "DtdoaHead: one cache line");

/// Storage for a DtdoaEngine's tags: each tag's state is taken from chunks in the order the
/// tags are created, a whole number of cache lines apart, and freed with the engine. A stream
/// visits the tags in the order it created them (every tag hears one broadcast after another),
/// so what a record touches advances by one fixed stride, which the hardware prefetchers
/// follow; the heap would put other blocks (map and hash nodes) between tags, at strides that
/// vary. Chunks double from 64 kB to 16 MB (at 10,000 tags, 16 MB chunks ran the batched records
/// 6 % faster than 2 MB ones).
class TagArena {
 public:
  TagArena() = default;
  TagArena(const TagArena&) = delete;
  TagArena& operator=(const TagArena&) = delete;
  /// `bytes` rounded up to 64, at an address aligned to 64.
  void* take(std::size_t bytes);
  std::size_t chunk_bytes() const noexcept;  ///< held in chunks, taken or not

 private:
  struct Free {
    void operator()(std::byte* p) const noexcept;
  };
  struct Chunk {
    std::unique_ptr<std::byte, Free> data;
    std::size_t size = 0;
  };
  std::vector<Chunk> chunks_;
  std::size_t used_ = 0;  // bytes taken of the last chunk
};

/// The benchmark's side-by-side (bench/dtdoa_rate.cpp): an engine whose tags solve each cycle
/// on the dense storage of the TDoA algorithm (solve_tdoa_general) instead of FixedTdoa. Call
/// before the first record; not an option a user needs (the two give the same fixes).
struct DtdoaEngineAccess {
  static void use_dense_solver(DtdoaEngine& engine);
};

}  // namespace detail
}  // namespace uwb::sync
