// The DTDoA tag pipeline's speed (issue: >= 1,000,000 fixes per second per core), eight ways in
// the same run: the fast path (decoded frames -> DtdoaTag -> DtdoaFix values), with the anchor
// clock fits shared by the tags (as DtdoaEngine does) and per tag; decoded frames
// -> position records; rx records in memory -> each tag's DtdoaTag -> position records; the
// same records through uwb::sync::DtdoaEngine (routed by receiver id), streamed from the whole
// run's records in memory and in batches that a reader has just written (what a live server
// pushes), and the engine on the general (dynamic-size) TDoA solver; and the engine on two
// threads, the tags split in two.
// The records come from the simulator: the thesis lab (master + 5 anchors, 3 ms slots, 1.1 ms
// pair gap), static tags spread over the room, hanyang channel, 0.45 ns jitter. The paths that
// keep a whole run's fixes write them into storage touched before their clock starts
// (reserve_touched), so the timed loop is the pipeline's work, not the kernel's page faults.
//
//   uwb_dtdoa_rate [--tags N] [--seconds S] [--seed N] [--height] [--rounds N] [--batch N]
//                  [--profile ROUNDS] [--profile-records] [--step-tol M] [--lambda0 L] [--csv FILE]
//
// --batch N: the records of the batched path per batch (1024).
// --csv FILE writes one row per path (path, fixes, seconds, fixes_per_s, us_per_fix) of the
// best rounds; bench/dtdoa_rate.gp draws docs/img/dtdoa_rate.png from a 3-D and a 2-D file.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <thread>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "uwb/sim/simulator.hpp"
#include "uwb/sync/dtdoa.hpp"

#include "../src/sync/dtdoa_internal.hpp"  // the dense-solver side-by-side

namespace {

using namespace uwb;

struct Args {
  int tags = 200;
  double seconds = 5;
  std::uint64_t seed = 1;
  bool height = false;
  int rounds = 5;           // timed rounds after a warm-up; the best of each path is reported
  int batch = 1024;         // records per batch of the batched records path
  int profile_rounds = 0;  // > 0: only the decoded-frames path, this many times (for perf)
  bool profile_records = false;  // with --profile: the records path instead
  double step_tol_m = 0;   // > 0: the solver's step tolerance instead of DtdoaOptions' default
  double lambda0 = 0;      // > 0: the solver's initial LM damping instead of the default
  std::string csv;         // non-empty: each path's best round also written here (for the figure)
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    const auto next = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "uwb_dtdoa_rate: %s needs a value\n", k.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (k == "--tags") a.tags = std::atoi(next());
    else if (k == "--seconds") a.seconds = std::atof(next());
    else if (k == "--seed") a.seed = std::strtoull(next(), nullptr, 10);
    else if (k == "--height") a.height = true;
    else if (k == "--profile") a.profile_rounds = std::atoi(next());
    else if (k == "--profile-records") a.profile_records = true;
    else if (k == "--rounds") a.rounds = std::max(1, std::atoi(next()));
    else if (k == "--batch") {
      a.batch = std::atoi(next());
      if (a.batch < 1) {
        std::fprintf(stderr, "uwb_dtdoa_rate: --batch must be at least 1\n");
        std::exit(2);
      }
    }
    else if (k == "--step-tol") a.step_tol_m = std::atof(next());
    else if (k == "--lambda0") a.lambda0 = std::atof(next());
    else if (k == "--csv") a.csv = next();
    else {
      std::fprintf(stderr, "usage: uwb_dtdoa_rate [--tags N] [--seconds S] [--seed N] [--height] [--rounds N] [--batch N] [--profile ROUNDS [--profile-records]] [--step-tol M] [--lambda0 L] [--csv FILE]\n");
      std::exit(k == "--help" || k == "-h" ? 0 : 2);
    }
  }
  return a;
}

sim::Device device(std::string id, sim::Role role, const Vec3& p, sim::Rng& rng) {
  sim::Device d;
  d.id = std::move(id);
  d.role = role;
  d.trajectory = sim::make_static(p);
  d.clock.offset_s = rng.uniform(0, 17);
  d.clock.skew_ppm = rng.uniform(-10, 10);
  return d;
}

struct Run {
  double seconds = 0;
  std::size_t fixes = 0;
  double iterations = 0;  // solver iterations, summed (fast path)
  std::uint64_t rejected = 0;  // fixes the gates rejected (fast path)
  double heap_per_tag = -1;  // bytes of heap an engine's tag holds after the run (glibc only; else -1)
  std::vector<sync::DtdoaFix> fixes_out;  // the fast path's fixes, in order
  std::vector<int> fix_tags;              // ... and the tag of each
};

// Bytes of heap in use (glibc's mallinfo2), or -1 where there is no glibc.
double heap_in_use() {
#if defined(__GLIBC__)
  const struct mallinfo2 m = mallinfo2();
  return static_cast<double>(m.uordblks + m.hblkhd);  // small blocks and mmap-ed ones
#else
  return -1;
#endif
}

// `v` with room for `n` elements whose memory has been written once. glibc maps a block of
// over 32 MB fresh from the kernel at every allocation, and the kernel backs it only when it is
// first written, a page fault per 4 kB page: at 10,000 tags a round's position records (44 MB
// written of the 73 MB reserved) cost the timed loop some 11,000 faults, over a quarter of the
// streamed path's time, for storage that is the bench's, not the pipeline's; a consumer
// handing fixes on (to a file, a socket) reuses a small buffer. Smaller blocks come back warm
// from glibc's heap after the first round, which is why fewer tags did not show it.
template <class T>
void reserve_touched(std::vector<T>& v, std::size_t n, const T& value) {
  v.assign(n, value);
  v.clear();
}

// dense: the tags solve on the dense storage of the TDoA algorithm (solve_tdoa_general), the
// benchmark's side-by-side, through the pipeline's private header.
Run time_pipeline(const Site& site, const std::vector<Record>& recs, sync::DtdoaOptions o, bool dense = false) {
  o.emit_tdoa = false;
  std::vector<Record> out;
  // Before the heap is read: only the engine's own is counted.
  reserve_touched(out, recs.size() / 8, Record(PositionRecord{}));
  const double heap0 = heap_in_use();
  sync::DtdoaEngine engine(site, o);
  if (dense) sync::detail::DtdoaEngineAccess::use_dense_solver(engine);
  const auto t0 = std::chrono::steady_clock::now();
  for (const Record& r : recs) engine.push(r, out);
  engine.flush(out);
  Run run;
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.fixes = out.size();
  if (heap0 >= 0 && out.size() <= recs.size() / 8 && engine.tag_count() > 0)
    run.heap_per_tag = (heap_in_use() - heap0) / static_cast<double>(engine.tag_count());
  return run;
}

// The records path as a live server runs it: records come in batches that its reader has just
// written (decoded from the wire or a file), so they are in cache when pushed, and each batch's
// fixes are handed on (the output buffer reused). Only the pushes are timed: bringing a batch
// into cache is the reader's work, done here by copying it from the run's records (assigning
// over the last batch's, so its strings and payloads keep their storage). time_pipeline
// instead streams all of the run's records (about 400 bytes each with the relayed payload) from
// memory once, as a replay of a stored run does.
Run time_batches(const Site& site, const std::vector<Record>& recs, std::size_t batch, sync::DtdoaOptions o) {
  o.emit_tdoa = false;
  sync::DtdoaEngine engine(site, o);
  std::vector<Record> in(std::min(batch, recs.size())), out;
  out.reserve(in.size());
  Run run;
  std::chrono::steady_clock::duration pushing{};
  for (std::size_t i = 0; i < recs.size(); i += batch) {
    const std::size_t n = std::min(batch, recs.size() - i);
    const auto first = recs.begin() + static_cast<std::ptrdiff_t>(i);
    std::copy(first, first + static_cast<std::ptrdiff_t>(n), in.begin());
    out.clear();
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < n; ++k) engine.push(in[k], out);
    pushing += std::chrono::steady_clock::now() - t0;
    run.fixes += out.size();
  }
  out.clear();
  const auto t0 = std::chrono::steady_clock::now();
  engine.flush(out);
  pushing += std::chrono::steady_clock::now() - t0;
  run.fixes += out.size();
  run.seconds = std::chrono::duration<double>(pushing).count();
  return run;
}

// Tags T0 .. T<n-1> sharing one site and one copy of the options (as DtdoaEngine shares them)
// and, with `shared_fits`, one set of anchor-master clock fits (else each tag fits every anchor
// itself).
std::vector<sync::DtdoaTag> make_tags(const Site& site, const sync::DtdoaOptions& o, int tags, bool shared_fits) {
  std::vector<sync::DtdoaTag> pipes;
  pipes.reserve(static_cast<std::size_t>(tags));
  const auto clocks =
      shared_fits ? sync::make_anchor_clocks(site.anchors.size(), o.anchor_sync) : nullptr;
  const auto shared_site = std::make_shared<const Site>(site);
  const auto shared_opts = std::make_shared<const sync::DtdoaOptions>(o);
  for (int i = 0; i < tags; ++i)
    pipes.emplace_back(std::string("T").append(std::to_string(i)), shared_site, shared_opts, clocks);
  return pipes;
}

// The same pipeline on frames decoded beforehand (decode_frame: what a tag's radio driver
// hands over), pushed straight to each tag's DtdoaTag: no string ids or payload maps per frame.
Run time_frames(const Site& site, const std::vector<std::pair<int, sync::DtdoaFrame>>& frames,
                int tags, sync::DtdoaOptions o) {
  o.emit_tdoa = false;
  std::vector<sync::DtdoaTag> pipes = make_tags(site, o, tags, true);
  std::vector<Record> out;
  reserve_touched(out, frames.size() / 8, Record(PositionRecord{}));
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& [tag, f] : frames) pipes[static_cast<std::size_t>(tag)].push(f, out);
  for (auto& p : pipes) p.flush(out);
  Run run;
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.fixes = out.size();
  return run;
}

// rx records pushed straight to their tag's DtdoaTag::push(RxRecord, out), as a tag's own
// firmware takes what its radio hears: the records path without DtdoaEngine's routing by
// receiver id (the receiver of each record is looked up beforehand, as for the frames).
Run time_tag_records(const Site& site, const std::vector<Record>& recs, const std::vector<int>& rx_tag,
                     int tags, sync::DtdoaOptions o) {
  o.emit_tdoa = false;
  std::vector<sync::DtdoaTag> pipes = make_tags(site, o, tags, true);
  std::vector<Record> out;
  reserve_touched(out, recs.size() / 8, Record(PositionRecord{}));
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < recs.size(); ++i)
    pipes[static_cast<std::size_t>(rx_tag[i])].push(*std::get_if<RxRecord>(&recs[i]), out);
  for (auto& p : pipes) p.flush(out);
  Run run;
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.fixes = out.size();
  return run;
}

// The records path on `shards` threads at once: the tags split by index over that many
// DtdoaEngines (each with its own anchor clock fits, as separate server processes would
// have), each fed its share of the records. The wall time of the whole, so the rate is the
// machine's, not one core's.
Run time_sharded(const Site& site, const std::vector<std::vector<Record>>& shards, sync::DtdoaOptions o) {
  o.emit_tdoa = false;
  std::vector<std::size_t> fixes(shards.size(), 0);
  std::vector<std::vector<Record>> outs(shards.size());
  for (std::size_t w = 0; w < shards.size(); ++w)
    reserve_touched(outs[w], shards[w].size() / 8, Record(PositionRecord{}));
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> workers;
  for (std::size_t w = 0; w < shards.size(); ++w)
    workers.emplace_back([&, w] {
      sync::DtdoaEngine engine(site, o);
      std::vector<Record>& out = outs[w];
      for (const Record& r : shards[w]) engine.push(r, out);
      engine.flush(out);
      fixes[w] = out.size();
    });
  for (std::thread& t : workers) t.join();
  Run run;
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const std::size_t f : fixes) run.fixes += f;
  return run;
}

// The fast path: decoded frames in, DtdoaFix values out (no records, nothing allocated). With
// `shared`, the tags share one set of anchor-master clock fits, as DtdoaEngine's do; without,
// each tag fits every anchor itself, as a tag's own firmware would.
Run time_fast(const Site& site, const std::vector<std::pair<int, sync::DtdoaFrame>>& frames,
              int tags, sync::DtdoaOptions o, bool shared) {
  std::vector<sync::DtdoaTag> pipes = make_tags(site, o, tags, shared);
  std::vector<sync::DtdoaFix> out;
  reserve_touched(out, frames.size() / 8, sync::DtdoaFix{});
  std::vector<int> tags_out;
  reserve_touched(tags_out, frames.size() / 8, 0);
  sync::DtdoaFix fix;
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& [tag, f] : frames)
    if (pipes[static_cast<std::size_t>(tag)].push(f, fix) == sync::DtdoaEvent::kFix) {
      out.push_back(fix);
      tags_out.push_back(tag);
    }
  for (std::size_t i = 0; i < pipes.size(); ++i)
    if (pipes[i].flush(fix) == sync::DtdoaEvent::kFix) {
      out.push_back(fix);
      tags_out.push_back(static_cast<int>(i));
    }
  Run run;
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  run.fixes = out.size();
  for (const sync::DtdoaFix& x : out) run.iterations += x.iterations;
  for (const auto& p : pipes) run.rejected += p.counters().rejected_fixes;
  run.fixes_out = std::move(out);
  run.fix_tags = std::move(tags_out);
  return run;
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = parse(argc, argv);
  sim::Scenario s;
  s.name = "dtdoa-rate";
  s.duration_s = a.seconds;
  s.seed = a.seed;
  s.site.bounds = sim::Box{Vec3(0, 0, 0), Vec3(12, 9, 3)};
  s.channel = sim::channel_preset("hanyang");
  s.outputs.truth_rate_hz = 0;
  s.protocol = sim::DtdoaProtocol{.master = "M"};
  sim::Rng rng(a.seed, "bench");
  const Vec3 anchors[] = {{0.3, 0.3, 2.6}, {4.135, 4.5, 0.5}, {7.753, 8.7, 2.6},
                          {9.5, 2.983, 1.0}, {0.3, 7.652, 1.2}, {3.926, 0.3, 0.8}};
  Site site;
  for (int i = 0; i < 6; ++i) {
    std::string id = i == 0 ? std::string("M") : std::string("A").append(std::to_string(i));
    s.devices.push_back(device(id, i == 0 ? sim::Role::kMaster : sim::Role::kAnchor, anchors[i], rng));
    Anchor an;
    an.id = id;
    an.p_world = anchors[i];
    if (i == 0) an.role = "master";
    site.anchors.push_back(an);
  }
  const double z = 1.2;
  for (int i = 0; i < a.tags; ++i)
    s.devices.push_back(device(std::string("T").append(std::to_string(i)), sim::Role::kTag,
                               Vec3(rng.uniform(1, 11), rng.uniform(1, 8), a.height ? z : rng.uniform(0.8, 2)), rng));
  std::vector<Record> recs;
  sim::RecordSink sink(s, [&](const Record& r) {
    if (const auto* x = std::get_if<RxRecord>(&r); x && x->rx[0] == 'T') recs.push_back(r);
  });
  sim::simulate(s, sink);
  std::printf("uwb_dtdoa_rate: seed %llu, %d tags, %.1f s simulated, %zu rx records at tags%s\n",
              static_cast<unsigned long long>(a.seed), a.tags, a.seconds, recs.size(),
              a.height ? ", known height 1.2 m (2-D)" : ", 3-D");
  sync::DtdoaOptions o;
  if (a.step_tol_m > 0) o.solver.step_tolerance_m = a.step_tol_m;
  if (a.lambda0 > 0) o.solver.lm_initial_lambda = a.lambda0;
  if (a.height) {
    o.solver.dim = 2;
    o.solver.known_height_m = z;
  }
  std::vector<std::pair<int, sync::DtdoaFrame>> frames;
  std::vector<int> rx_tag;
  frames.reserve(recs.size());
  rx_tag.reserve(recs.size());
  for (const Record& r : recs) {
    const auto& x = std::get<RxRecord>(r);
    rx_tag.push_back(std::atoi(x.rx.c_str() + 1));
    frames.emplace_back(rx_tag.back(), sync::decode_frame(x, site));
  }
  if (a.profile_rounds > 0) {
    double secs = 0;
    std::size_t fixes = 0;
    for (int round = 0; round < a.profile_rounds; ++round) {
      const Run fr = a.profile_records ? time_pipeline(site, recs, o) : time_fast(site, frames, a.tags, o, true);
      secs += fr.seconds;
      fixes += fr.fixes;
    }
    std::printf("  %s only: %.2f us/fix over %d rounds\n", a.profile_records ? "records path" : "fast path",
                1e6 * secs / fixes, a.profile_rounds);
    return 0;
  }
  // Two shards (this machine has 2 cores): even and odd tags.
  std::vector<std::vector<Record>> shards(2);
  for (std::size_t i = 0; i < recs.size(); ++i) shards[static_cast<std::size_t>(rx_tag[i] % 2)].push_back(recs[i]);
  // Interleaved rounds (the first a warm-up); each path's best round is reported, which on a
  // shared machine is the one least disturbed by other work.
  Run fixed, gen, fr, fast, own, tr, sh, bt;
  const auto best = [](Run& b, const Run& r) {
    if (b.fixes == 0 || r.seconds < b.seconds) b = r;
  };
  for (int round = 0; round <= a.rounds; ++round) {
    const Run f1 = time_pipeline(site, recs, o), g1 = time_pipeline(site, recs, o, true);
    const Run r1 = time_frames(site, frames, a.tags, o), q1 = time_fast(site, frames, a.tags, o, true);
    const Run w1 = time_fast(site, frames, a.tags, o, false);
    const Run t1 = time_tag_records(site, recs, rx_tag, a.tags, o);
    const Run s1 = time_sharded(site, shards, o);
    const Run b1 = time_batches(site, recs, static_cast<std::size_t>(a.batch), o);
    if (round == 0) continue;
    best(bt, b1);
    best(tr, t1);
    best(sh, s1);
    best(fixed, f1);
    best(gen, g1);
    best(fr, r1);
    best(fast, q1);
    best(own, w1);
  }
  std::printf("  best of %d rounds:\n", a.rounds);
  std::printf("  fast path (frames -> fixes):  %zu fixes in %.3f s = %.0f fixes/s (%.2f us/fix, %.2f solver iterations/fix, %llu rejected)\n",
              fast.fixes, fast.seconds, fast.fixes / fast.seconds, 1e6 * fast.seconds / fast.fixes,
              fast.iterations / static_cast<double>(fast.fixes), static_cast<unsigned long long>(fast.rejected));
  {
    std::map<int, int> hist;
    for (const sync::DtdoaFix& x : fast.fixes_out) ++hist[x.iterations];
    std::printf("  iterations per fix:");
    for (const auto& [k, v] : hist) std::printf(" %d:%d", k, v);
    std::printf("\n");
  }
  std::printf("  fast path, fits per tag:      %zu fixes in %.3f s = %.0f fixes/s (%.2f us/fix)\n",
              own.fixes, own.seconds, own.fixes / own.seconds, 1e6 * own.seconds / own.fixes);
  std::printf("  frames -> position records:   %zu fixes in %.3f s = %.0f fixes/s (%.2f us/fix)\n",
              fr.fixes, fr.seconds, fr.fixes / fr.seconds, 1e6 * fr.seconds / fr.fixes);
  std::printf("  records -> DtdoaTag (no routing): %zu fixes in %.3f s = %.0f fixes/s (%.2f us/fix)\n",
              tr.fixes, tr.seconds, tr.fixes / tr.seconds, 1e6 * tr.seconds / tr.fixes);
  std::printf("  records, fixed-size solver:   %zu fixes in %.3f s = %.0f fixes/s (%.2f us/fix)\n",
              fixed.fixes, fixed.seconds, fixed.fixes / fixed.seconds, 1e6 * fixed.seconds / fixed.fixes);
  if (fixed.heap_per_tag >= 0)
    std::printf("  engine's heap per tag:        %.2f kB after the run (glibc mallinfo2; the engine's whole heap over its tags)\n",
                fixed.heap_per_tag / 1024);
  std::printf("  records, batches of %-9d %zu fixes in %.3f s = %.0f fixes/s (%.2f us/fix)\n", a.batch, bt.fixes,
              bt.seconds, bt.fixes / bt.seconds, 1e6 * bt.seconds / bt.fixes);
  std::printf("  records, 2 engines on 2 threads: %zu fixes in %.3f s = %.0f fixes/s for the machine (%.2f x one engine)\n",
              sh.fixes, sh.seconds, sh.fixes / sh.seconds, fixed.seconds / sh.seconds);
  std::printf("  records, general solver:      %zu fixes in %.3f s = %.0f fixes/s (%.2f us/fix)\n",
              gen.fixes, gen.seconds, gen.fixes / gen.seconds, 1e6 * gen.seconds / gen.fixes);
  // What the step tolerance costs in accuracy: the same fixes solved to a 1 nm step.
  {
    sync::DtdoaOptions tight = o;
    tight.solver.step_tolerance_m = 1e-9;
    const Run t = time_fast(site, frames, a.tags, tight, true);
    std::map<std::pair<int, double>, Vec3> tight_fix;
    for (std::size_t i = 0; i < t.fixes_out.size(); ++i)
      tight_fix[{t.fix_tags[i], t.fixes_out[i].t}] = t.fixes_out[i].p_world;
    std::vector<double> dp;
    for (std::size_t i = 0; i < fast.fixes_out.size(); ++i)
      if (const auto it = tight_fix.find({fast.fix_tags[i], fast.fixes_out[i].t}); it != tight_fix.end())
        dp.push_back((it->second - fast.fixes_out[i].p_world).norm());
    std::sort(dp.begin(), dp.end());
    const double p9999 = dp.empty() ? 0 : dp[static_cast<std::size_t>(0.9999 * static_cast<double>(dp.size() - 1))];
    const auto over_mm = static_cast<std::size_t>(dp.end() - std::upper_bound(dp.begin(), dp.end(), 1e-3));
    std::printf("  step tolerance %.0e m against 1e-9 m: %zu / %zu fixes, %zu in both, |dp| p99.99 %.2e m, "
                "max %.2e m, %zu over 1 mm; %.2f / %.2f iterations/fix\n",
                o.solver.step_tolerance_m, fast.fixes, t.fixes, dp.size(), p9999, dp.empty() ? 0.0 : dp.back(), over_mm,
                fast.iterations / static_cast<double>(fast.fixes), t.iterations / static_cast<double>(t.fixes));
  }
  if (!a.csv.empty()) {
    std::FILE* f = std::fopen(a.csv.c_str(), "w");
    if (!f) {
      std::fprintf(stderr, "uwb_dtdoa_rate: cannot write %s\n", a.csv.c_str());
      return 1;
    }
    std::fprintf(f, "path,fixes,seconds,fixes_per_s,us_per_fix\n");
    const std::pair<const char*, const Run*> rows[] = {
        {"fast path (frames -> fixes)", &fast},      {"fast path, fits per tag", &own},
        {"frames -> position records", &fr},         {"records -> DtdoaTag", &tr},
        {"records -> DtdoaEngine", &fixed},          {"records in batches -> DtdoaEngine", &bt},
        {"records, 2 engines on 2 threads", &sh},
        {"records, general solver", &gen}};
    for (const auto& [name, r] : rows)
      std::fprintf(f, "\"%s\",%zu,%.6f,%.0f,%.4f\n", name, r->fixes, r->seconds, r->fixes / r->seconds,
                   1e6 * r->seconds / r->fixes);
    if (std::fclose(f) != 0) {
      std::fprintf(stderr, "uwb_dtdoa_rate: cannot write %s\n", a.csv.c_str());
      return 1;
    }
  }
  std::printf("  ratios: records fixed / general %.2fx; fast path / records %.2fx; fast path / records -> DtdoaTag %.2fx; "
              "fast path / frames -> records %.2fx; shared fits / per-tag fits %.2fx; records in batches / streamed %.2fx\n",
              gen.seconds / fixed.seconds, fixed.seconds / fast.seconds, tr.seconds / fast.seconds,
              fr.seconds / fast.seconds, own.seconds / fast.seconds, fixed.seconds / bt.seconds);
  return 0;
}
