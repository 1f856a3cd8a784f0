// A map of people from pairwise ranges only (docs/relative.md, thesis 2.2): six nodes on a
// 15 x 15 m area, noisy ranges (sigma 0.1 m), two links missing. Classical MDS (2.3)-(2.7) needs
// every link, so the incomplete matrix goes to weighted SMACOF (missing links weight 0), started
// from the classical solution on the shortest-path completion. The map is unique only up to a
// rotation, a translation and a flip (2.8)-(2.9): to compare it with the truth we align it by
// Procrustes with a reflection allowed (eq. (2.11)'s roto-translation plus alpha S). WAY removes
// that ambiguity on board from the moving node's turn (relative::Way, docs/relative.md).
//
// Prints each node's error after the alignment and the stress; exits 1 if the map is not usable
// or a node is off by more than 0.5 m. Seed 1.
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <string>

#include "uwb/core/random.hpp"
#include "uwb/relative/procrustes.hpp"
#include "uwb/relative/smacof.hpp"

int main() {
  namespace rel = uwb::relative;
  constexpr int kNodes = 6;
  constexpr double kSigma_m = 0.1;
  uwb::Rng rng(1);
  rel::Points<2> truth(2, kNodes);
  for (int i = 0; i < kNodes; ++i) truth.col(i) = uwb::Vec2(rng.uniform(0, 15), rng.uniform(0, 15));

  // Ranges with noise; links 0-3 and 2-5 not measured (blocked, out of range).
  uwb::MatX range = uwb::MatX::Zero(kNodes, kNodes), weight = uwb::MatX::Ones(kNodes, kNodes);
  for (int i = 0; i < kNodes; ++i) {
    weight(i, i) = 0;
    for (int j = i + 1; j < kNodes; ++j)
      range(i, j) = range(j, i) = (truth.col(i) - truth.col(j)).norm() + kSigma_m * rng.normal();
  }
  weight(0, 3) = weight(3, 0) = weight(2, 5) = weight(5, 2) = 0;

  const rel::Embedding<2> map = rel::smacof<2>(range, weight);
  std::printf("SMACOF: status %s, %d iterations, stress %.4f m^2\n",
              std::string(uwb::to_string(map.status)).c_str(), map.iterations, map.stress);
  if (!uwb::usable(map.status)) return 1;

  // Scoring only: the best rigid motion (with reflection) of the map onto the truth.
  rel::ProcrustesOptions po;
  po.allow_reflection = true;
  const rel::Alignment<2> al = rel::align_procrustes<2>(map.points, truth, uwb::VecX(), po);
  const rel::Points<2> aligned = al.dst_T_src.apply(map.points);
  double worst = 0;
  for (int i = 0; i < kNodes; ++i) {
    const double e = (aligned.col(i) - truth.col(i)).norm();
    worst = std::max(worst, e);
    std::printf("node %d: true (%5.2f, %5.2f) m, mapped (%5.2f, %5.2f) m, error %.3f m\n", i,
                truth(0, i), truth(1, i), aligned(0, i), aligned(1, i), e);
  }
  std::printf("alignment %s (reflection %s), RMS %.3f m; worst node %.3f m\n",
              std::string(uwb::to_string(al.status)).c_str(),
              al.dst_T_src.reflection() ? "needed" : "not needed", al.rms_m, worst);
  return worst <= 0.5 ? 0 : 1;
}
