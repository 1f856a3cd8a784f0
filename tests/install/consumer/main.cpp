// Consumer of an installed uwbkit: solves one noise-free fix and round-trips a record.
#include <cmath>
#include <iostream>
#include <vector>

#include "uwb/io/jsonl.hpp"
#include "uwb/solve/multilateration.hpp"

int main() {
  const uwb::Vec3 truth(1.0, 2.0, 1.5);
  std::vector<uwb::solve::RangeObs> obs;
  for (const uwb::Vec3& a : {uwb::Vec3(0, 0, 0), uwb::Vec3(10, 0, 3), uwb::Vec3(0, 10, 0),
                             uwb::Vec3(10, 10, 3), uwb::Vec3(5, -4, 2)})
    obs.push_back({a, (truth - a).norm(), 0.1});
  const auto fix = uwb::solve::solve_gauss_newton(obs);
  const double err = (fix.p_world - truth).norm();
  const auto line = uwb::io::to_jsonl(uwb::RangeRecord{.t = 1, .tag = "T", .anchor = "A", .range_m = 2});
  std::cout << "status " << uwb::to_string(fix.status) << " error " << err << " record " << line << "\n";
  return (fix.status == uwb::SolveStatus::kOk && err < 1e-9) ? 0 : 1;
}
