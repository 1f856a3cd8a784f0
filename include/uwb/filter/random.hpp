/// @file random.hpp
/// The seeded generator of the particle filter: uwb::Rng (core/random.hpp). Every draw comes from
/// an Rng built from an explicit seed, and the same seed gives the same particles with any
/// standard library.
#pragma once

#include "uwb/core/random.hpp"

namespace uwb::filter {

using Rng = uwb::Rng;

}  // namespace uwb::filter
