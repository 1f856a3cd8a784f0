// Batch solver for side-by-side comparisons (bench/compare_scipy.py): reads N range problems
// from a text file, solves each with uwbkit's Gauss-Newton (LLS start included), and writes the
// estimates. Timing covers the solves only (not the file I/O), repeated over the whole batch
// until at least --min-seconds have passed, and is printed as solves per second.
//
// Input: first line "N M" (problems, anchors per problem), then one line per problem:
//   sigma ax1 ay1 az1 ... axM ayM azM r1 ... rM
// Output (--out): one line "x y z status" per problem.
// --path span (default) calls solve_gauss_newton & co. (the general API, which returns a
// Result with heap vectors); --path fixed calls FixedMultilateration<3, 16> directly (the
// allocation-free path of fixed_multilateration.hpp: same algorithm, FixedSolution out).
// Usage: uwb_batch_solve IN OUT [--min-seconds S] [--solver gn|lm|lls] [--path span|fixed]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "uwb/solve/fixed_multilateration.hpp"
#include "uwb/solve/multilateration.hpp"

int main(int argc, char** argv) {
  if (argc < 3 || std::string(argv[1]) == "--help") {
    std::cerr << "usage: uwb_batch_solve IN OUT [--min-seconds S] [--solver gn|lm|lls] [--path span|fixed]\n";
    return argc < 3 ? 2 : 0;
  }
  double min_seconds = 1.0;
  std::string solver = "gn";
  std::string path = "span";
  for (int i = 3; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--min-seconds")) min_seconds = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--solver")) solver = argv[i + 1];
    else if (!std::strcmp(argv[i], "--path")) path = argv[i + 1];
    else { std::cerr << "uwb_batch_solve: unknown option " << argv[i] << "\n"; return 2; }
  }
  std::ifstream in(argv[1]);
  std::size_t n = 0, m = 0;
  if (!(in >> n >> m) || m < 4 || m > 64) { std::cerr << argv[1] << ":1: expected 'N M'\n"; return 2; }
  std::vector<std::vector<uwb::solve::RangeObs>> problems(n, std::vector<uwb::solve::RangeObs>(m));
  for (std::size_t k = 0; k < n; ++k) {
    double sigma = 0;
    in >> sigma;
    for (auto& o : problems[k]) in >> o.anchor.x() >> o.anchor.y() >> o.anchor.z();
    for (auto& o : problems[k]) { in >> o.range_m; o.sigma_m = sigma; }
    if (!in) { std::cerr << argv[1] << ":" << k + 2 << ": malformed problem\n"; return 2; }
  }
  if (path != "span" && path != "fixed") { std::cerr << "uwb_batch_solve: --path span|fixed\n"; return 2; }
  if (m > static_cast<std::size_t>(uwb::solve::kFixedCapacity) && path == "fixed") {
    std::cerr << "uwb_batch_solve: --path fixed holds at most " << uwb::solve::kFixedCapacity << " anchors\n";
    return 2;
  }
  std::vector<uwb::Vec3> est(n);
  std::vector<uwb::SolveStatus> status(n);
  uwb::solve::Options opts;
  uwb::solve::FixedMultilateration<3> fixed;
  auto solve_one = [&](std::size_t k) {
    const auto& p = problems[k];
    if (path == "fixed") {
      if (fixed.load(p, opts) != uwb::SolveStatus::kOk) { status[k] = uwb::SolveStatus::kInvalidInput; return; }
      const auto s = solver == "lm" ? fixed.levenberg_marquardt() : solver == "lls" ? fixed.linear() : fixed.gauss_newton();
      est[k] = fixed.to_world(s.p);
      status[k] = s.status;
      return;
    }
    const auto r = solver == "lm"    ? uwb::solve::solve_levenberg_marquardt(p, opts)
                   : solver == "lls" ? uwb::solve::solve_linear(p, opts)
                                     : uwb::solve::solve_gauss_newton(p, opts);
    est[k] = r.p_world;
    status[k] = r.status;
  };
  std::size_t passes = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double elapsed = 0;
  do {
    for (std::size_t k = 0; k < n; ++k) solve_one(k);
    ++passes;
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } while (elapsed < min_seconds);
  std::ofstream o(argv[2]);
  o.precision(17);
  for (std::size_t k = 0; k < n; ++k)
    o << est[k].x() << " " << est[k].y() << " " << est[k].z() << " " << uwb::to_string(status[k]) << "\n";
  const double rate = static_cast<double>(n * passes) / elapsed;
  std::printf("uwbkit %s (%s path): %zu problems x %zu passes in %.3f s: %.0f solves/s (%.3f us/solve)\n", solver.c_str(), path.c_str(), n,
              passes, elapsed, rate, 1e6 / rate);
  return 0;
}
