#pragma once
/// The lockstep side of onboard navigation (docs/ICD.md, "Onboard navigation"): uvms_nav holds
/// the raw sensor messages of its vehicle until it has every one that a SIM_TICK names, then
/// takes them in order. Each raw message carries a per-channel counter `seq`, so a lost
/// datagram shows as a gap even when a later one of the same tick arrived; the plant
/// re-publishes every raw message of the tick with the tick, so in lockstep a lossy bus only
/// costs time (the filter sees the same messages in the same order: the run is the same).
#include <cstdint>
#include <iterator>
#include <limits>
#include <map>
#include <vector>

#include "uvms/ahrs_t.hpp"
#include "uvms/depth_t.hpp"
#include "uvms/dvl_t.hpp"
#include "uvms/imu_t.hpp"
#include "uvms/tick_t.hpp"
#include "uvms/usbl_t.hpp"

namespace uvms::bus {

class RawSensorSync {
 public:
  /// The messages of one tick, each channel in seq order.
  struct Batch {
    std::vector<imu_t> imu;
    std::vector<dvl_t> dvl;
    std::vector<depth_t> depth;
    std::vector<ahrs_t> ahrs;
    std::vector<usbl_t> usbl;
  };

  /// Adds a checked message (validate.h). A message already held or already taken (same seq,
  /// a re-publication) is ignored.
  void Add(const imu_t& m) { imu_.Add(m); }
  void Add(const dvl_t& m) { dvl_.Add(m); }
  void Add(const depth_t& m) { depth_.Add(m); }
  void Add(const ahrs_t& m) { ahrs_.Add(m); }
  void Add(const usbl_t& m) { usbl_.Add(m); }

  /// True when, for every raw channel the tick names (tick_t.imu_utime, ...; -1 names none),
  /// the message with that utime and every message before it not yet taken are held.
  bool Holds(const tick_t& tick) const {
    return imu_.Holds(tick.imu_utime) && dvl_.Holds(tick.dvl_utime) &&
           depth_.Holds(tick.depth_utime) && ahrs_.Holds(tick.ahrs_utime) &&
           usbl_.Holds(tick.usbl_utime);
  }

  /// Takes the messages up to those the tick names. With `allow_gaps` (real time) it takes
  /// whatever is held with a utime up to the named one and skips what is missing.
  Batch Take(const tick_t& tick, bool allow_gaps) {
    Batch b;
    b.imu = imu_.Take(tick.imu_utime, allow_gaps);
    b.dvl = dvl_.Take(tick.dvl_utime, allow_gaps);
    b.depth = depth_.Take(tick.depth_utime, allow_gaps);
    b.ahrs = ahrs_.Take(tick.ahrs_utime, allow_gaps);
    b.usbl = usbl_.Take(tick.usbl_utime, allow_gaps);
    return b;
  }

  /// Messages skipped over gaps so far (real time only) [-].
  int64_t skipped() const {
    return imu_.skipped + dvl_.skipped + depth_.skipped + ahrs_.skipped + usbl_.skipped;
  }

 private:
  template <class Msg>
  struct Channel {
    std::map<int64_t, Msg> pending;  // by seq
    int64_t next_seq = 0;            // first seq not yet taken
    int64_t taken_utime = -1;        // utime of the last message taken
    int64_t skipped = 0;

    void Add(const Msg& m) {
      // The largest seq is ignored: next_seq = seq + 1 after taking it would overflow.
      if (m.seq >= next_seq && m.seq < std::numeric_limits<int64_t>::max()) {
        pending.emplace(m.seq, m);
      }
    }
    // The seq of the held message with `utime`, or -1.
    int64_t SeqOf(int64_t utime) const {
      for (const auto& [seq, m] : pending) {
        if (m.utime == utime) return seq;
      }
      return -1;
    }
    bool Holds(int64_t utime) const {
      if (utime < 0 || utime <= taken_utime) return true;
      const int64_t last = SeqOf(utime);
      if (last < 0) return false;
      // Every seq from next_seq to last is held (keys are unique and sorted).
      const auto from = pending.find(next_seq);
      return from != pending.end() &&
             static_cast<int64_t>(std::distance(from, pending.find(last))) == last - next_seq;
    }
    std::vector<Msg> Take(int64_t utime, bool allow_gaps) {
      std::vector<Msg> out;
      if (utime < 0 || utime <= taken_utime) return out;
      while (!pending.empty()) {
        auto it = pending.begin();
        if (it->second.utime > utime) break;
        if (it->first != next_seq) {
          if (!allow_gaps) break;
          skipped += it->first - next_seq;
        }
        next_seq = it->first + 1;
        taken_utime = it->second.utime;
        out.push_back(it->second);
        pending.erase(it);
      }
      return out;
    }
  };

  Channel<imu_t> imu_;
  Channel<dvl_t> dvl_;
  Channel<depth_t> depth_;
  Channel<ahrs_t> ahrs_;
  Channel<usbl_t> usbl_;
};

}  // namespace uvms::bus
