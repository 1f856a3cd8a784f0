// Relative maps per second: uwbkit's classical MDS (thesis (2.3)-(2.7)) and SMACOF
// (relative/smacof.hpp) on a set of distance matrices, for the side-by-side with
// sklearn.manifold.MDS in bench/compare_sklearn_mds.py, which writes the matrices, runs this
// program on them and sklearn on the same ones, and prints the ratio and both stresses.
//
// Methods: `classical` (the squared matrix through classical_mds<2>), `smacof` (smacof<2> with
// the classical start, default SmacofOptions: at most 300 iterations, relative tolerance 1e-9
// on the stress). Each matrix set is solved in --rounds rounds of at least
// --min-seconds / rounds each, and the best round is kept (the machine is shared).
// Printed: "ns_per_solve <v>", "mean_iterations <v>", "mean_stress <v>" (raw stress
// sum_{i<j} (delta_ij - d_ij)^2, what sklearn calls stress_); --output FILE writes, per matrix,
// its stress and then the n x 2 points, one "x y" line per node.
//
// Without --input it draws its own matrices (seed 1): --count matrices of --n nodes uniform in a
// square of side 15 m (n = 6, the thesis's 225 m^2) or 6 m * sqrt(n) (same density), ranges
// with sigma 0.1 m.
// Input format: "count n", then count matrices of n x n numbers (row-major, whitespace).
// Usage: uwb_mds_rate --method classical|smacof [--input F] [--output F] [--n N] [--count C]
//        [--min-seconds S] [--rounds R] [--tolerance T]   (T: SmacofOptions::relative_tolerance)
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "uwb/relative/classical_mds.hpp"
#include "uwb/relative/smacof.hpp"

namespace {

using uwb::MatX;
using uwb::relative::Embedding;

std::vector<MatX> draw(int n, int count) {
  std::mt19937_64 rng(1);
  const double side = n <= 6 ? 15.0 : 6.0 * std::sqrt(static_cast<double>(n));
  std::uniform_real_distribution<double> u(0.0, side);
  std::normal_distribution<double> g(0.0, 0.1);
  std::vector<MatX> out;
  for (int c = 0; c < count; ++c) {
    MatX p(2, n);
    for (Eigen::Index k = 0; k < p.size(); ++k) p(k) = u(rng);
    MatX r = MatX::Zero(n, n);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < j; ++i) r(i, j) = r(j, i) = (p.col(i) - p.col(j)).norm() + g(rng);
    out.push_back(r);
  }
  return out;
}

bool read(const std::string& path, std::vector<MatX>& out) {
  std::ifstream f(path);
  int count = 0, n = 0;
  if (!(f >> count >> n) || count < 1 || n < 3) return false;
  for (int c = 0; c < count; ++c) {
    MatX r(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (!(f >> r(i, j))) return false;
    out.push_back(r);
  }
  return true;
}

Embedding<2> solve(const MatX& r, bool classical, const uwb::relative::SmacofOptions& o) {
  if (classical) return uwb::relative::classical_mds<2>(r.cwiseProduct(r), o.classical);
  return uwb::relative::smacof<2>(r, MatX(), o);
}

}  // namespace

int main(int argc, char** argv) {
  std::string method = "classical", input, output;
  int n = 6, count = 200, rounds = 5;
  double min_seconds = 2.0;
  uwb::relative::SmacofOptions opts;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has = i + 1 < argc;
    if (a == "--method" && has) method = argv[++i];
    else if (a == "--input" && has) input = argv[++i];
    else if (a == "--output" && has) output = argv[++i];
    else if (a == "--n" && has) n = std::stoi(argv[++i]);
    else if (a == "--count" && has) count = std::stoi(argv[++i]);
    else if (a == "--min-seconds" && has) min_seconds = std::stod(argv[++i]);
    else if (a == "--rounds" && has) rounds = std::stoi(argv[++i]);
    else if (a == "--tolerance" && has) opts.relative_tolerance = std::stod(argv[++i]);
    else {
      std::fprintf(stderr,
                   "usage: uwb_mds_rate --method classical|smacof [--input F] [--output F] "
                   "[--n N] [--count C] [--min-seconds S] [--rounds R] [--tolerance T]\n");
      return 2;
    }
  }
  if (method != "classical" && method != "smacof") {
    std::fprintf(stderr, "uwb_mds_rate: --method must be classical or smacof\n");
    return 2;
  }
  const bool classical = method == "classical";
  std::vector<MatX> ms;
  if (!input.empty()) {
    if (!read(input, ms)) {
      std::fprintf(stderr, "uwb_mds_rate: %s: expected \"count n\" then count n x n matrices\n",
                   input.c_str());
      return 1;
    }
  } else {
    ms = draw(n, count);
  }
  n = static_cast<int>(ms.front().rows());

  // One pass for the results, then the timed rounds.
  std::vector<Embedding<2>> res;
  double stress = 0, iters = 0;
  int not_ok = 0;
  for (const MatX& r : ms) {
    res.push_back(solve(r, classical, opts));
    stress += res.back().stress;
    iters += res.back().iterations;
    if (res.back().status != uwb::SolveStatus::kOk) ++not_ok;
  }
  double best_ns = 1e300;
  double sink = 0;
  for (int round = 0; round < rounds; ++round) {
    long solves = 0;
    const auto t0 = std::chrono::steady_clock::now();
    double el = 0;
    do {
      for (const MatX& r : ms) sink += solve(r, classical, opts).stress;
      solves += static_cast<long>(ms.size());
      el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    } while (el < min_seconds / rounds);
    best_ns = std::min(best_ns, el * 1e9 / static_cast<double>(solves));
  }
  std::printf("%s MDS, %zu matrices of %d nodes, best of %d rounds (checksum %.3g)\n",
              method.c_str(), ms.size(), n, rounds, sink);
  std::printf("ns_per_solve %.1f\n", best_ns);
  std::printf("mean_iterations %.2f\n", iters / static_cast<double>(ms.size()));
  std::printf("mean_stress %.9g\n", stress / static_cast<double>(ms.size()));
  std::printf("status_not_ok %d\n", not_ok);
  if (!output.empty()) {
    std::FILE* f = std::fopen(output.c_str(), "w");
    if (!f) {
      std::fprintf(stderr, "uwb_mds_rate: cannot write %s\n", output.c_str());
      return 1;
    }
    for (const Embedding<2>& e : res) {
      std::fprintf(f, "%.17g\n", e.stress);
      for (Eigen::Index i = 0; i < e.points.cols(); ++i)
        std::fprintf(f, "%.17g %.17g\n", e.points(0, i), e.points(1, i));
    }
    std::fclose(f);
  }
  return 0;
}
