// uvms_bench_auth: microseconds to sign and to verify one message of the authenticated bus
// (common/bus auth.h: HMAC-SHA256 trailer) for payload sizes of the bus's messages (a tick is
// 110 bytes, a command of 8 thrusters and 4 joints 150, a 4-vehicle SIM_TRUTH about 1.5 kB).
// Warm: the same message again and again (caches hot). Cold: before each signature and each
// verification 32 MiB are written (the caches flushed, as in a lockstep run where a controller
// wakes up after the plant's physics step on the same core), and only the call is timed.
// Not a test: run it by hand, `build/bench/uvms_bench_auth [ITERATIONS]`; docs/SECURITY.md.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "uvms/bus/auth.h"

int main(int argc, char** argv) {
  const int iterations = argc > 1 ? std::atoi(argv[1]) : 200000;
  if (iterations <= 0) {
    std::fprintf(stderr, "usage: uvms_bench_auth [ITERATIONS > 0]\n");
    return 2;
  }
  using Clock = std::chrono::steady_clock;
  std::vector<uint8_t> key(32, 0x5a);
  uvms::bus::BusAuth tx(key, uvms::bus::PlantSender(), 1);
  uvms::bus::BusAuth rx(key, uvms::bus::CtrlSender("UVMS0"), 1);
  std::vector<uint8_t> junk(32u << 20, 1);
  unsigned sink = 0;
  auto flush = [&] {
    for (size_t i = 0; i < junk.size(); i += 64) junk[i] = static_cast<uint8_t>(junk[i] + 1);
    sink += junk[12345];
  };
  const int cold_iterations = 300;
  std::printf("%8s %12s %12s %16s %16s\n", "bytes", "sign [us]", "verify [us]", "cold sign [us]",
              "cold verify [us]");
  for (const size_t size : {110u, 150u, 400u, 1500u, 8000u}) {
    std::vector<uint8_t> payload(size, 0x42), wire;
    const auto t0 = Clock::now();
    for (int i = 0; i < iterations; ++i) tx.Sign("SIM_TICK", payload.data(), payload.size(), &wire);
    const auto t1 = Clock::now();
    int ok = 0;
    std::vector<std::vector<uint8_t>> msgs(64);
    for (auto& m : msgs) tx.Sign("SIM_TICK", payload.data(), payload.size(), &m);
    const auto t2 = Clock::now();
    for (int i = 0; i < iterations; ++i) {
      // Verify without the replay check getting in the way: a fresh seq each time.
      tx.Sign("SIM_TICK", payload.data(), payload.size(), &wire);
      ok += rx.Verify("SIM_TICK", wire.data(), wire.size()).ok;
    }
    const auto t3 = Clock::now();
    const double sign_us = std::chrono::duration<double, std::micro>(t1 - t0).count() / iterations;
    const double both_us = std::chrono::duration<double, std::micro>(t3 - t2).count() / iterations;
    double cold_sign = 0.0, cold_verify = 0.0;
    int cold_ok = 0;
    for (int i = 0; i < cold_iterations; ++i) {
      flush();
      const auto a = Clock::now();
      tx.Sign("SIM_TICK", payload.data(), payload.size(), &wire);
      const auto b = Clock::now();
      flush();
      const auto c = Clock::now();
      cold_ok += rx.Verify("SIM_TICK", wire.data(), wire.size()).ok;
      const auto d = Clock::now();
      cold_sign += std::chrono::duration<double, std::micro>(b - a).count();
      cold_verify += std::chrono::duration<double, std::micro>(d - c).count();
    }
    std::printf("%8zu %12.3f %12.3f %16.3f %16.3f%s\n", size, sign_us, both_us - sign_us,
                cold_sign / cold_iterations, cold_verify / cold_iterations,
                ok == iterations && cold_ok == cold_iterations ? "" : "  (some verifications failed!)");
  }
  return sink == 0xffffffffu ? 1 : 0;  // (uses the flushes' reads)
}
