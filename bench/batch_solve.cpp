// Batch solver for side-by-side comparisons (bench/compare_scipy.py): reads N range problems
// from a text file, solves each with uwbkit's Gauss-Newton (LLS start included), and writes the
// estimates. Timing covers the solves only (not the file I/O), repeated over the whole batch
// until at least --min-seconds have passed, and is printed as solves per second.
//
// Input: first line "N M" (problems, anchors per problem), then one line per problem:
//   sigma ax1 ay1 az1 ... axM ayM azM r1 ... rM
// Output (--out): one line "x y z status" per problem.
// Usage: uwb_batch_solve IN OUT [--min-seconds S] [--solver gn|lm|lls]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "uwb/solve/multilateration.hpp"

int main(int argc, char** argv) {
  if (argc < 3 || std::string(argv[1]) == "--help") {
    std::cerr << "usage: uwb_batch_solve IN OUT [--min-seconds S] [--solver gn|lm|lls]\n";
    return argc < 3 ? 2 : 0;
  }
  double min_seconds = 1.0;
  std::string solver = "gn";
  for (int i = 3; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--min-seconds")) min_seconds = std::atof(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--solver")) solver = argv[i + 1];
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
  std::vector<uwb::solve::Result> out(n);
  uwb::solve::Options opts;
  auto solve = [&](const std::vector<uwb::solve::RangeObs>& p) {
    if (solver == "lm") return uwb::solve::solve_levenberg_marquardt(p, opts);
    if (solver == "lls") return uwb::solve::solve_linear(p, opts);
    return uwb::solve::solve_gauss_newton(p, opts);
  };
  std::size_t passes = 0;
  const auto t0 = std::chrono::steady_clock::now();
  double elapsed = 0;
  do {
    for (std::size_t k = 0; k < n; ++k) out[k] = solve(problems[k]);
    ++passes;
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } while (elapsed < min_seconds);
  std::ofstream o(argv[2]);
  o.precision(17);
  for (const auto& r : out)
    o << r.p_world.x() << " " << r.p_world.y() << " " << r.p_world.z() << " " << uwb::to_string(r.status) << "\n";
  const double rate = static_cast<double>(n * passes) / elapsed;
  std::printf("uwbkit %s: %zu problems x %zu passes in %.3f s: %.0f solves/s (%.3f us/solve)\n", solver.c_str(), n,
              passes, elapsed, rate, 1e6 / rate);
  return 0;
}
