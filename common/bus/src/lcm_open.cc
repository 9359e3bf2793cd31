#include "uvms/bus/lcm_open.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <random>

#include "uvms/bus/kernel_filter.h"
#include "uvms/bus/link_faults.h"

namespace uvms::bus {
namespace {

constexpr const char* kRouteFix =
    "Fix: multicast needs a route. On a machine with only a loopback interface run "
    "`sudo ip route add 224.0.0.0/4 dev lo` (scripts/setup_multicast.sh does it; "
    "./run_tests.sh calls that script), check that no firewall drops UDP multicast, "
    "or pass another URL with --lcm-url (e.g. memq:// inside one process).";

struct UdpmTarget {
  std::string group;
  int port = 0;
};

// Parses "udpm://GROUP:PORT?opts". Throws LcmOpenError on a malformed URL.
UdpmTarget ParseUdpm(const std::string& url) {
  const std::string prefix = "udpm://";
  std::string rest = url.substr(prefix.size());
  const auto q = rest.find('?');
  if (q != std::string::npos) rest = rest.substr(0, q);
  UdpmTarget t;
  const auto colon = rest.find(':');
  t.group = rest.substr(0, colon);
  if (colon != std::string::npos) {
    const std::string port = rest.substr(colon + 1);
    char* end = nullptr;
    const long p = std::strtol(port.c_str(), &end, 10);
    if (port.empty() || *end != '\0' || p <= 0 || p > 65535) {
      throw LcmOpenError("LCM URL '" + url + "': port '" + port +
                         "' is not a number in 1..65535. Use udpm://GROUP:PORT?ttl=0.");
    }
    t.port = static_cast<int>(p);
  } else {
    t.port = 7667;
  }
  if (t.group.empty()) t.group = "239.255.76.67";
  in_addr addr{};
  if (inet_pton(AF_INET, t.group.c_str(), &addr) != 1 ||
      (ntohl(addr.s_addr) >> 28) != 0xE) {
    throw LcmOpenError("LCM URL '" + url + "': '" + t.group +
                       "' is not an IPv4 multicast address (224.0.0.0/4). "
                       "Use e.g. udpm://239.255.76.67:7667?ttl=0.");
  }
  return t;
}

// A connected UDP socket to the group fails with ENETUNREACH when no route exists.
void CheckMulticastRoute(const std::string& url, const UdpmTarget& t) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) {
    throw LcmOpenError("LCM URL '" + url + "': cannot create a UDP socket: " +
                       std::strerror(errno) + ".");
  }
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(static_cast<uint16_t>(t.port));
  inet_pton(AF_INET, t.group.c_str(), &sa.sin_addr);
  const int rc = ::connect(fd, reinterpret_cast<sockaddr*>(&sa), sizeof(sa));
  const int err = errno;
  ::close(fd);
  if (rc != 0) {
    throw LcmOpenError("LCM URL '" + url + "': no route to multicast group " + t.group + " (" +
                       std::strerror(err) + "). " + kRouteFix);
  }
}

class SelfTestHandler {
 public:
  void Handle(const lcm::ReceiveBuffer*, const std::string&) { received_ = true; }
  bool received_ = false;
};

}  // namespace

std::string DefaultLcmUrl() {
  if (const char* u = std::getenv("UVMS_LCM_URL"); u != nullptr && *u != '\0') return u;
  if (const char* u = std::getenv("LCM_DEFAULT_URL"); u != nullptr && *u != '\0') return u;
  return kDefaultLcmUrl;
}

std::unique_ptr<lcm::LCM> OpenLcm(const std::string& url, int self_test_timeout_ms) {
  const bool udpm = url.rfind("udpm://", 0) == 0;
  UdpmTarget target;
  if (udpm) {
    target = ParseUdpm(url);
    CheckMulticastRoute(url, target);
  }
  // This process's sockets on the port before the instance exists: the one it adds is its own
  // receive socket (RestrictToChannels, kernel_filter.h).
  const std::vector<unsigned long> sockets_before =
      udpm ? internal::UdpSocketInodes(target.port) : std::vector<unsigned long>{};
  auto lcm = std::make_unique<lcm::LCM>(url);
  if (!lcm->good()) {
    throw LcmOpenError("LCM URL '" + url +
                       "': LCM could not be initialised (see LCM's message above: a bad URL, "
                       "a port in use without SO_REUSEADDR, or no multicast). " +
                       (udpm ? std::string(kRouteFix) : std::string("Check the URL.")));
  }
  if (udpm) {
    // Self test: a message on a private channel must come back through the kernel.
    std::random_device rd;
    const std::string channel = kSelfTestChannelPrefix + std::to_string(::getpid()) + "_" +
                                std::to_string(rd());
    SelfTestHandler handler;
    lcm::Subscription* sub = lcm->subscribe(channel, &SelfTestHandler::Handle, &handler);
    const uint8_t payload = 0;
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::milliseconds(self_test_timeout_ms);
    auto next_publish = std::chrono::steady_clock::now();
    while (!handler.received_ && std::chrono::steady_clock::now() < deadline) {
      if (std::chrono::steady_clock::now() >= next_publish) {
        lcm->publish(channel, &payload, 1);
        next_publish += std::chrono::milliseconds(100);
      }
      lcm->handleTimeout(20);
    }
    lcm->unsubscribe(sub);
    if (!handler.received_) {
      throw LcmOpenError("LCM URL '" + url + "': a self-test message published on group " +
                         target.group + " port " + std::to_string(target.port) +
                         " did not come back within " + std::to_string(self_test_timeout_ms) +
                         " ms: multicast does not reach this host's own sockets. " + kRouteFix);
    }
    internal::RegisterUdpmSocket(lcm.get(), target.group, target.port, sockets_before);
  }
  return lcm;
}

std::unique_ptr<lcm::LCM> OpenLcmOrExit(const std::string& url, const std::string& process) {
  try {
    const LinkFaultConfig faults = LinkFaultConfigFromEnv();
    if (faults.active()) {
      std::cerr << process << ": test option: lossy bus, dropping " << faults.drop * 100.0
                << "% of received datagrams, delaying them " << faults.delay_s * 1e3
                << " ms (UVMS_BUS_DROP, UVMS_BUS_DELAY_MS, seed " << faults.seed << ")"
                << std::endl;
    }
  } catch (const std::invalid_argument& e) {
    std::cerr << process << ": error: " << e.what() << std::endl;
    std::exit(2);
  }
  try {
    return OpenLcm(url);
  } catch (const LcmOpenError& e) {
    std::cerr << process << ": error: " << e.what() << std::endl;
    std::exit(3);
  }
}

}  // namespace uvms::bus
