// lcmtypes/gen_fits.py on test-only types (fits_nested/fitsnest.lcm) with what the bus types do
// not use yet: arrays of a nested struct, int8_t/int16_t counts, 2-D string arrays, two counts
// in one array. The same checks as test_fits.cc against LCM's own encoding.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "fitsnest/uvms_fits.hpp"
#include "fitsnest/uvms_fits_samples.hpp"
// after the generated headers
#include "fits_checks.h"

namespace {

TEST(GeneratedFitsNested, NestedStructsAndOddCounts) {
  int forged = 0;
  const std::vector<std::string> names = fits_checks::CheckAllTypes(&forged);
  EXPECT_EQ(names, (std::vector<std::string>{"fitsnest.inner_t", "fitsnest.outer_t"}));
  // inner_t: n; outer_t: m, items' n (1 or 3 of them), fixed[2]'s n, k, r, c; 3 forgeries each.
  EXPECT_EQ(forged, 3 * (1 + (1 + 1 + 2 + 3)) + 3 * (1 + (1 + 3 + 2 + 3)));
}

}  // namespace
