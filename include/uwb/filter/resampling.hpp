/// @file resampling.hpp
/// Resampling and the effective sample size of a weighted particle set.
///
/// Systematic resampling (Kitagawa 1996; Douc, Cappe & Moulines 2005, short key [DCM05]): one
/// uniform u in [0, 1) places n equally spaced pointers (i + u) / n, i = 0..n-1, on the
/// cumulative weights; particle j is copied once per pointer in its interval. So each particle j
/// is copied floor(n w_j) or ceil(n w_j) times and E[copies_j] = n w_j (unbiased), with the
/// lowest variance of the usual schemes for one random number.
///
/// Effective sample size (Kong, Liu & Wong 1994): ESS = 1 / sum_j w_j^2 for normalised weights,
/// n for equal weights, 1 when one particle holds all the weight.
#pragma once

#include <span>

namespace uwb::filter {

/// Writes n = indices.size() ancestor indices for normalised `weights` (sum 1; the last interval
/// absorbs rounding) and pointer offset u in [0, 1). Indices come out sorted.
/// Preconditions (UWB_CHECK): weights non-empty, u in [0, 1).
void systematic_resample(std::span<const double> weights, double u, std::span<int> indices);

/// 1 / sum w^2 of normalised weights (0 for an empty span).
double effective_sample_size(std::span<const double> weights);

}  // namespace uwb::filter
