/// @file rigidity.hpp
/// Whether a graph of links pins a map down up to an isometry: generic global rigidity by the
/// stress-matrix test of Gortler, Healy & Thurston (2010) (Connelly's sufficient condition,
/// shown necessary by them): at a generic configuration p, a graph on n >= D + 2 nodes is
/// globally rigid in R^D iff it has an equilibrium stress whose stress matrix has rank
/// n - D - 1. We draw p at random (fixed seed), take a random equilibrium stress from the left
/// null space of the rigidity matrix, and count the stress matrix's non-zero eigenvalues.
///
/// Why: with missing links a node with D + 1 links can still sit on a 2-separator that lets
/// part of the map fold over; SMACOF would then return one of two exact fits as if it were the
/// map. The test is randomised only in its configuration; with a fixed seed it is deterministic
/// and, generically, exact (a false "not rigid" has probability zero).
#pragma once

#include <cstdint>

#include "uwb/core/types.hpp"

namespace uwb::relative {

/// True when the graph of links (weight > 0; empty weight = complete) on n nodes is generically
/// globally rigid in R^D. Complete graphs and n <= D + 1 complete graphs: true.
template <int D>
bool globally_rigid(const MatX& weight, int n, std::uint64_t seed = 1);

}  // namespace uwb::relative
