#pragma once
/// Channel filtering in the kernel for an LCM udpm:// instance (Linux).
///
/// Every process on a udpm:// URL receives every datagram of the bus: LCM's receive thread wakes
/// up, reads it and only then drops it when no handler is subscribed to its channel. With one
/// controller per vehicle, each controller thus handles the sensor datagrams of all vehicles:
/// the team's cost grows as N^2. RestrictToChannels attaches a classic BPF socket filter to
/// the instance's receive socket that keeps only LCM datagrams whose channel is one of a given
/// list (plus every fragment of a fragmented message, whose channel only the first one names,
/// and anything that is not an LCM datagram, which LCM itself then judges); the others are
/// dropped by the kernel before they wake the process. Nothing on the bus changes: the filter
/// drops only datagrams that LCM would have dropped itself, provided that `channels` are
/// exactly the channels the process subscribes to (plain names, no regular expressions).
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

namespace uvms::bus {

/// Restricts what the receive socket of `lcm` (an instance made by OpenLcm on a udpm:// URL,
/// after at least one subscription: LCM creates that socket at the first) hands to the
/// process to the datagrams of `channels`. Call it once every subscription is made, and only
/// in a process that owns the instance (every subscription on it must be in `channels`).
/// Returns "" when the filter is attached; otherwise why not (not udpm://, the socket was not
/// found, the kernel refused it), and then nothing is changed: the instance receives
/// everything, as without the call. UVMS_BUS_KERNEL_FILTER=0 in the environment turns it off
/// (for comparisons: the same binaries with and without it).
std::string RestrictToChannels(lcm::LCM* lcm, const std::vector<std::string>& channels);

/// Attaches the same filter to the UDP socket `fd` (a UdpmReceiver's, udpm_receiver.h).
/// Returns "" when attached, otherwise why not (nothing is changed then).
/// UVMS_BUS_KERNEL_FILTER=0 turns it off as well.
std::string RestrictSocketToChannels(int fd, const std::vector<std::string>& channels);

/// Makes the receive socket of `lcm` (as for RestrictToChannels) receive nothing, for a process
/// that reads the bus through a UdpmReceiver of its own instead: the socket leaves the group
/// (with IP_MULTICAST_ALL off, so that it does not get the host's other groups either), so the
/// sending kernel no longer copies each datagram for it, and LCM's receive thread never wakes
/// (if the socket cannot leave, a filter that drops everything). Returns "" when done,
/// otherwise why not.
std::string SilenceLcmReceiveSocket(lcm::LCM* lcm);

/// The filter program RestrictToChannels attaches (struct sock_filter words, 8 bytes each),
/// exposed for tests; empty if the channels cannot be expressed (empty or too long a name).
std::vector<unsigned char> ChannelFilterProgram(const std::vector<std::string>& channels);

namespace internal {
/// Called by OpenLcm: remembers which receive socket belongs to `lcm` (udpm://GROUP:PORT).
void RegisterUdpmSocket(const lcm::LCM* lcm, const std::string& group, int port,
                        const std::vector<unsigned long>& before);
/// The group and port of `lcm` if OpenLcm made it on a udpm:// URL and told its receive socket
/// apart, and that socket still exists (so that a later instance at the same address is not
/// taken for it); else false.
bool UdpmEndpoint(const lcm::LCM* lcm, std::string* group, int* port);
/// The bytes waiting on `lcm`'s receive socket (FIONREAD: the next datagram's size, 0 when it
/// is empty) that LCM's receive thread has not read yet; -1 if the socket is not known.
long QueuedOnLcmSocket(const lcm::LCM* lcm);
/// The inode and port of `lcm`'s receive socket (host_sockets.h reads its drop count); false
/// if the socket is not known.
bool LcmSocketInode(const lcm::LCM* lcm, unsigned long* inode, int* port);
/// The inodes of this process's UDP sockets bound to `port` (OpenLcm takes them before it
/// creates an instance, so that the new one is told apart from those of other instances).
std::vector<unsigned long> UdpSocketInodes(int port);
}  // namespace internal

}  // namespace uvms::bus
