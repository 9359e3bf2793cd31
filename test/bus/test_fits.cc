// The generated pre-decode check (uvms/uvms_fits.hpp, lcmtypes/gen_fits.py) against LCM's own
// encoding, for every type of the .lcm files: a valid message walks to exactly its encoded size
// and decodes; every truncation is refused; every count field forged (+1, 2^31-1, -1) is refused
// by Fits<T> and, for the types the processes receive, by uvms::bus::Decode with its error text.
// Hand-written offsets that a field added before a count had moved would fail here.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "uvms/uvms_fits.hpp"
#include "uvms/uvms_fits_samples.hpp"
// after the generated headers
#include "fits_checks.h"

namespace {

TEST(GeneratedFits, EveryTypeValidTruncatedAndForged) {
  int forged = 0;
  const std::vector<std::string> names = fits_checks::CheckAllTypes(&forged);
  EXPECT_EQ(names.size(), 16u) << "a type added to lcmtypes/: update this count";
  // 14 count fields in all (actuator_cmd_t 3, truth_t 3, modem_packet_t 2, 6 types with one),
  // forged 3 ways at 2 non-zero sample counts.
  EXPECT_EQ(forged, 14 * 3 * 2);
}

TEST(GeneratedFits, RefusesShortAndNullDatagrams) {
  EXPECT_FALSE(uvms::fits::Fits<uvms::tick_t>(nullptr, 100));
  const uint8_t eight[8] = {};
  EXPECT_FALSE(uvms::fits::Fits<uvms::tick_t>(eight, 8));
  EXPECT_FALSE(uvms::fits::Fits<uvms::tick_t>(eight, -1));
}

// A string length of 0 would make LCM's decode assign (size_t)-1 characters.
TEST(GeneratedFits, RefusesZeroStringLength) {
  uvms::event_t e{};
  e.source = "a";
  std::vector<uint8_t> buf = fits_checks::Encode(e);
  ASSERT_TRUE(uvms::fits::Fits<uvms::event_t>(buf.data(), static_cast<int>(buf.size())));
  const size_t source_len_at = 8 + 8 + 1;  // fingerprint, utime, severity
  ASSERT_EQ(buf[source_len_at + 3], 2);     // "a" and its NUL
  buf[source_len_at + 3] = 0;
  EXPECT_FALSE(uvms::fits::Fits<uvms::event_t>(buf.data(), static_cast<int>(buf.size())));
}

}  // namespace
