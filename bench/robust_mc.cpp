// Robust solvers over random layouts: the longer Monte Carlo beside the unit test
// RobustMonteCarlo.RandomLayoutsOneOrTwoOutliers (tests/solve/robust_test.cpp), with the same
// layouts (n anchors around a 20 x 15 m hall, alternately low and high in 3-D, a tag inside,
// sigma 0.1 m, one or two outliers of +0.5 to +20 m, DTDoA against anchor 0) and the degrees of
// freedom left after the outliers are dropped as a parameter (1: the minimal case).
//
//   uwb_robust_mc [trials per case = 1000] [seed = 2262201] [min dof left = 1] [max dof = 3]
//
// Prints per case the fixes by status, the RMSE against the truth, the oracle's (the plain
// solver on the good measurements, started from the truth) and the plain solver's on the good
// measurements from its own start (what dropping the bad anchor gives a user), the ratios to
// both, and the 99th percentile and largest error of the robust fixes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "uwb/core/random.hpp"
#include "uwb/solve/multilateration.hpp"
#include "uwb/solve/robust.hpp"
#include "uwb/solve/tdoa.hpp"

using namespace uwb;
using namespace uwb::solve;

int main(int argc, char** argv) {
  const int trials = argc > 1 ? std::atoi(argv[1]) : 1000;
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 2262201;
  const int dof_lo = argc > 3 ? std::atoi(argv[3]) : 1, dof_hi = argc > 4 ? std::atoi(argv[4]) : 3;
  std::printf("seed %llu, %d trials per case\n", static_cast<unsigned long long>(seed), trials);
  std::printf("%-4s %-6s %-3s %-4s %8s %9s %7s %8s %7s %7s %8s  statuses\n", "dim", "kind", "out", "dof",
              "rmse_m", "oracle_m", "ratio", "plain_m", "ratio", "p99_m", "worst_m");
  for (int dof = dof_lo; dof <= dof_hi; ++dof)
    for (int dim : {2, 3})
      for (bool tdoa : {false, true})
        for (int outliers : {1, 2}) {
          Rng rng(mix_seed(seed, static_cast<std::uint64_t>(1000 * dof + dim * 100 + tdoa * 10 + outliers)));
          Options o;
          o.dim = dim;
          std::map<std::string, int> counts;
          std::vector<double> err;
          double se = 0, so = 0, sp = 0;
          for (int k = 0; k < trials; ++k) {
            // Anchors: dim + dof good ranges or pairs after the outliers are dropped, plus the
            // outliers, plus one (ranges: the dim + 1st; TDoA: the reference).
            const int na = dim + dof + outliers + 1;
            std::vector<Vec3> a;
            const double perimeter = 70, offset = rng.uniform() * perimeter;
            for (int i = 0; i < na; ++i) {
              const double u = std::fmod(offset + (i + rng.uniform(-0.3, 0.3)) * perimeter / na, perimeter);
              Vec3 x = u < 20 ? Vec3(u, 0, 0) : u < 35 ? Vec3(20, u - 20, 0) : u < 55 ? Vec3(55 - u, 15, 0) : Vec3(0, 70 - u, 0);
              x.z() = dim == 3 ? (i % 2 ? rng.uniform(0.2, 2.0) : rng.uniform(4.0, 6.1)) : 0.0;
              a.push_back(x);
            }
            const Vec3 p(rng.uniform(1, 19), rng.uniform(1, 14), dim == 3 ? rng.uniform(0.5, 2.0) : 0.0);
            std::vector<bool> bad(static_cast<std::size_t>(na), false);
            const int first = tdoa ? 1 : 0;
            for (int j = 0; j < outliers;) {
              const int b = first + static_cast<int>(rng.uniform() * (na - first));
              if (!bad[static_cast<std::size_t>(b)]) bad[static_cast<std::size_t>(b)] = true, ++j;
            }
            std::vector<double> meas;
            for (int i = 0; i < na; ++i)
              meas.push_back((p - a[static_cast<std::size_t>(i)]).norm() + 0.1 * rng.normal() +
                             (bad[static_cast<std::size_t>(i)] ? rng.uniform(0.5, 20.0) : 0.0));
            Result r, oracle, plain;
            if (!tdoa) {
              std::vector<RangeObs> obs, good;
              for (int i = 0; i < na; ++i) {
                obs.push_back({a[static_cast<std::size_t>(i)], meas[static_cast<std::size_t>(i)], 0.1});
                if (!bad[static_cast<std::size_t>(i)]) good.push_back(obs.back());
              }
              r = solve_robust(obs, o);
              oracle = solve_gauss_newton(good, o, &p);
              plain = solve_gauss_newton(good, o);
            } else {
              TdoaProblem pb;
              pb.anchors = a;
              pb.anchor_sigma_m.assign(static_cast<std::size_t>(na), 0.1);
              TdoaProblem gp = pb;
              for (int i = 1; i < na; ++i) {
                const double d = meas[static_cast<std::size_t>(i)] - meas[0];
                pb.pairs.push_back({0, i, d});
                if (!bad[static_cast<std::size_t>(i)]) gp.pairs.push_back({0, i, d});
              }
              r = solve_tdoa_robust(pb, o);
              oracle = solve_tdoa(gp, o, &p);
              plain = solve_tdoa(gp, o);
            }
            ++counts[std::string(to_string(r.status))];
            const double e = (r.p_world - p).norm();
            err.push_back(e);
            se += e * e;
            so += (oracle.p_world - p).squaredNorm();
            sp += (plain.p_world - p).squaredNorm();
          }
          std::sort(err.begin(), err.end());
          std::printf("%-4d %-6s %-3d %-4d %8.3f %9.3f %7.3f %8.3f %7.3f %7.3f %8.2f ", dim, tdoa ? "tdoa" : "ranges",
                      outliers, dof, std::sqrt(se / trials), std::sqrt(so / trials), std::sqrt(se / so),
                      std::sqrt(sp / trials), std::sqrt(se / sp), err[static_cast<std::size_t>(0.99 * (trials - 1))],
                      err.back());
          for (const auto& [name, c] : counts) std::printf(" %s %d", name.c_str(), c);
          std::printf("\n");
        }
  return 0;
}
