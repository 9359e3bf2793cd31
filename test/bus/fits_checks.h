// Checks of a generated uvms/uvms_fits.hpp against LCM's own encoding, for one type (shared by
// test_fits.cc, the bus types, and test_fits_nested.cc, test-only nested types). Include after
// the generated headers.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "uvms/bus/validate.h"

namespace fits_checks {

template <typename T>
std::vector<uint8_t> Encode(const T& m) {
  std::vector<uint8_t> buf(static_cast<size_t>(m.getEncodedSize()));
  EXPECT_EQ(m.encode(buf.data(), 0, static_cast<int>(buf.size())), static_cast<int>(buf.size()));
  return buf;
}

// Writes `value` big-endian into the count field's bytes.
inline void Forge(std::vector<uint8_t>* buf, const uvms::fits::CountField& c, int64_t value) {
  const auto u = static_cast<uint64_t>(value);
  for (int i = 0; i < c.bytes; ++i) {
    (*buf)[static_cast<size_t>(c.at + i)] = static_cast<uint8_t>(u >> (8 * (c.bytes - 1 - i)));
  }
}

inline int64_t ReadCount(const std::vector<uint8_t>& buf, const uvms::fits::CountField& c) {
  uint64_t u = 0;
  for (int i = 0; i < c.bytes; ++i) u = (u << 8) | buf[static_cast<size_t>(c.at + i)];
  const int shift = 64 - 8 * c.bytes;
  return static_cast<int64_t>(u << shift) >> shift;
}

// The types the processes receive have a uvms::bus::Decode overload.
template <typename T, typename = void>
struct HasBusDecode : std::false_type {};
template <typename T>
struct HasBusDecode<T, std::void_t<decltype(uvms::bus::Decode(
                           nullptr, 0, std::string(), static_cast<T*>(nullptr)))>>
    : std::true_type {};

template <typename T>
void CheckBusDecode(const std::vector<uint8_t>& buf, bool valid) {
  if constexpr (HasBusDecode<T>::value) {
    T m{};
    const std::string got =
        uvms::bus::Decode(buf.data(), static_cast<int>(buf.size()), "CH", &m);
    if (valid) {
      EXPECT_EQ(got, "");
    } else {
      EXPECT_EQ(got, "CH: " + std::to_string(buf.size()) + " bytes do not decode as " +
                         T::getTypeName() +
                         " (another type, a damaged datagram, or array counts beyond its size)");
    }
  }
}

template <typename T>
void CheckType(const char* name, int* forged) {
  SCOPED_TRACE(name);
  for (const int32_t n : {0, 1, 3}) {
    SCOPED_TRACE("counts " + std::to_string(n));
    T m{};
    uvms::fits::FillSample(&m, n);
    const std::vector<uint8_t> buf = Encode(m);
    const int size = static_cast<int>(buf.size());
    EXPECT_EQ(uvms::fits::WalkedSize<T>(buf.data(), size), size);
    EXPECT_TRUE(uvms::fits::Fits<T>(buf.data(), size));
    T back{};
    EXPECT_EQ(back.decode(buf.data(), 0, size), size);
    CheckBusDecode<T>(buf, true);
    for (int cut = 0; cut < size; ++cut) {
      EXPECT_FALSE(uvms::fits::Fits<T>(buf.data(), cut)) << "truncated to " << cut << " bytes";
    }
    if (n == 0) continue;  // an empty row admits any column count: nothing to forge
    const std::vector<uvms::fits::CountField> counts = uvms::fits::CountFields<T>(buf.data(), size);
    for (const auto& c : counts) {
      EXPECT_EQ(ReadCount(buf, c), n) << c.type << "." << c.field << " at byte " << c.at;
      const int64_t max = (int64_t{1} << (8 * c.bytes - 1)) - 1;  // 2^31-1 for an int32_t
      for (const int64_t value : {int64_t{n} + 1, max, int64_t{-1}}) {
        SCOPED_TRACE(std::string(c.field) + " forged to " + std::to_string(value));
        std::vector<uint8_t> bad = buf;
        Forge(&bad, c, value);
        EXPECT_FALSE(uvms::fits::Fits<T>(bad.data(), size));
        CheckBusDecode<T>(bad, false);
        ++*forged;
      }
    }
  }
}

// CheckType for every type of the generated header; returns their names, counts forged ones.
inline std::vector<std::string> CheckAllTypes(int* forged) {
  std::vector<std::string> names;
  uvms::fits::ForEachType([&](auto* tag, const char* name) {
    using T = std::remove_const_t<std::remove_pointer_t<decltype(tag)>>;
    names.emplace_back(name);
    CheckType<T>(name, forged);
  });
  return names;
}

}  // namespace fits_checks
