#pragma once
/// Opening an LCM instance with a check that it works, and a message that says why not.
#include <memory>
#include <stdexcept>
#include <string>

#include <lcm/lcm-cpp.hpp>

namespace uvms::bus {

/// The URL used when none is given: UDP multicast on the LCM default group, ttl=0 so that no
/// datagram leaves the host. Runs on a LAN set ttl=1 (see README).
inline constexpr const char* kDefaultLcmUrl = "udpm://239.255.76.67:7667?ttl=0";

/// $UVMS_LCM_URL if set, else $LCM_DEFAULT_URL if set, else kDefaultLcmUrl.
std::string DefaultLcmUrl();

/// Channels of the start-up self tests, not data: LCM's own udpm self test publishes
/// kLcmSelfTestChannel when an instance opens, OpenLcm publishes kSelfTestChannelPrefix + PID +
/// "_" + a random number. uvms_logger does not record them (IsSelfTestChannel).
inline constexpr const char* kLcmSelfTestChannel = "LCM_SELF_TEST";
inline constexpr const char* kSelfTestChannelPrefix = "UVMS_SELFTEST_";
/// True for kLcmSelfTestChannel and every channel starting with kSelfTestChannelPrefix.
inline bool IsSelfTestChannel(const std::string& channel) {
  return channel == kLcmSelfTestChannel || channel.rfind(kSelfTestChannelPrefix, 0) == 0;
}

/// Thrown by OpenLcm. what() says the cause and the fix.
class LcmOpenError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Opens `url` and checks that the instance is good. For udpm:// it also checks that the
/// multicast group has a route and that a message published on a private self-test channel
/// comes back within `self_test_timeout_ms`.
/// @throws LcmOpenError with the cause and the fix (the multicast route) when it does not work.
std::unique_ptr<lcm::LCM> OpenLcm(const std::string& url, int self_test_timeout_ms = 1000);

/// OpenLcm for a process's main(): on failure prints "<process>: error: ..." with the cause and
/// the fix to stderr and exits with code 3.
std::unique_ptr<lcm::LCM> OpenLcmOrExit(const std::string& url, const std::string& process);

}  // namespace uvms::bus
