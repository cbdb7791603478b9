#pragma once
// Shared helpers of the affect tests.
#include <catch2/catch.hpp>

#include "nadine/affect/affect_config.h"
#include "nadine/affect/affect_types.h"

namespace nadine::affect::test {

// Example 1's personality: warm, conscientious but nervous.
inline Personality example_host() {
  return Personality{0.3, 0.5, 0.2, 0.4, 0.6};
}

inline void check_pad(const Pad& actual, const Pad& expected, double tolerance = 1e-6) {
  for (int i = 0; i < 3; ++i) {
    INFO("axis " << i << ": " << actual[i] << " vs " << expected[i]);
    CHECK(actual[i] == Approx(expected[i]).margin(tolerance).epsilon(0));
  }
}

inline bool in_cube(const Pad& v) {
  for (double x : v) {
    if (!(x >= -1.0 && x <= 1.0)) return false;
  }
  return true;
}

}  // namespace nadine::affect::test
