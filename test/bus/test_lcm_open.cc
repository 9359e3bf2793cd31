// OpenLcm refuses what cannot work with a message that says the cause and the fix.
#include <gtest/gtest.h>

#include "uvms/bus/lcm_open.h"

namespace uvms::bus {
namespace {

std::string OpenError(const std::string& url) {
  try {
    OpenLcm(url, 300);
  } catch (const LcmOpenError& e) {
    return e.what();
  }
  return "";
}

TEST(LcmOpen, GoodUrlsOpen) {
  EXPECT_NE(OpenLcm("memq://"), nullptr);
  EXPECT_NE(OpenLcm("udpm://239.255.76.67:17703?ttl=0"), nullptr);
}

TEST(LcmOpen, BadPortNamesThePort) {
  const std::string e = OpenError("udpm://239.255.76.67:99999?ttl=0");
  EXPECT_NE(e.find("port '99999'"), std::string::npos) << e;
}

TEST(LcmOpen, NonMulticastGroupIsRefused) {
  const std::string e = OpenError("udpm://10.1.2.3:17704?ttl=0");
  EXPECT_NE(e.find("not an IPv4 multicast address"), std::string::npos) << e;
}

TEST(LcmOpen, UnknownProviderIsRefusedWithAFix) {
  const std::string e = OpenError("bogus://nothing");
  EXPECT_NE(e.find("could not be initialised"), std::string::npos) << e;
}

TEST(LcmOpen, DefaultUrlStaysOnTheHost) {
  EXPECT_NE(std::string(kDefaultLcmUrl).find("ttl=0"), std::string::npos);
}

}  // namespace
}  // namespace uvms::bus
