#include "dsr/dds/wire_transport.hpp"

// ChainingTransport.h first: Fast DDS 2.9's locator headers compile only in its include order.
#include <fastdds/rtps/transport/ChainingTransport.h>
#include <fastdds/rtps/network/SenderResource.h>
#include <fastdds/rtps/transport/ChainingTransportDescriptor.h>
#include <fastdds/rtps/transport/TransportReceiverInterface.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <map>
#include <mutex>

#include "dsr/dds/rtps_datagram.hpp"
#include "dsr/sync/mutex.hpp"
#include "one_locator.hpp"

namespace dsr::dds {

namespace {

namespace frtps = eprosima::fastrtps::rtps;
namespace fdrtps = eprosima::fastdds::rtps;
using Clock = std::chrono::steady_clock;
using frtps::IPLocator;

struct WireTransportDescriptor : fdrtps::ChainingTransportDescriptor {
  WireTransportDescriptor(std::shared_ptr<fdrtps::TransportDescriptorInterface> low, const WireOptions& o)
      : ChainingTransportDescriptor(low),
        udp(std::dynamic_pointer_cast<fdrtps::UDPv4TransportDescriptor>(low)),
        options(o) {}
  fdrtps::TransportInterface* create_transport() const override;

  std::shared_ptr<fdrtps::UDPv4TransportDescriptor> udp;  // null: shared memory, sent as Fast DDS does
  WireOptions options;
};

using detail::OneLocator;

// Why each part, measured on the project's 2-core VM (2026-12-23, grid:20x20, graph discovery):
// - Sending. Fast DDS 2.9's UDP send first looks the destination up in a per-transport statistics
//   list, a std::list searched linearly and never locked. At the source and the monitor, which know
//   every agent, that search was 11% of the whole machine's CPU during a start (perf); a thread
//   opening a channel (appending) while another searched aborted a discovery server
//   (OutputTrafficManager.hpp:87: it also fires on a send to a destination no channel was opened
//   for, which the discovery server does); and every datagram first costs a failing
//   setsockopt(SO_SNDTIMEO). Here a unicast datagram is one sendto, never blocking (a full socket
//   buffer drops it, as Fast DDS's non-blocking mode does: RTPS repairs what reliability needs).
// - Goodbyes. A participant's dispose received makes Fast DDS 2.9 remove that participant on the
//   receive thread while its lease timer may be checking it on the event thread, and
//   PDP::check_remote_participant_liveliness then asserts on the cleared proxy (PDP.cpp:1140):
//   1 in 3 grid:20x20 runs ended with an abort as the participants left. Dropped, the leaving
//   participant's endpoints are still unmatched at once by their own disposes (sent as they are
//   deleted, before the participant), and its proxy goes at the end of its lease.
// - Announcements. Fast DDS 2.9 sends a participant's announcement again to every peer it knows
//   each time it discovers a new one (PDPSimple::assignRemoteEndpoints): the source and the monitor
//   sent 86 000 each to 400 agents during one start, and their receive buffers overflowed (160 000
//   datagrams dropped, then repaired by SEDP heartbeats). Held to one per destination per gap:
//   186 000 datagrams in all instead of 900 000, none dropped, ready in 15 s instead of 18-21.
//   Likewise the heartbeats of its endpoint announcers, which it sends to every matched reader at
//   each new match: 160 000 to the agents of one start, each answered by an acknowledgement to the
//   source. A reader missing an announcement asks again at the next heartbeat it gets.
class WireTransport : public fdrtps::ChainingTransport {
 public:
  explicit WireTransport(const WireTransportDescriptor& descriptor)
      : ChainingTransport(descriptor),
        udp_(descriptor.udp),
        options_(descriptor.options),
        holds_back_(options_.announcement_gap.count() > 0 || options_.heartbeat_gap.count() > 0) {}

  ~WireTransport() override {
    if (socket_ >= 0) close(socket_);
  }

  bool init(const frtps::PropertyPolicy* properties = nullptr) override {
    if (!ChainingTransport::init(properties)) return false;
    if (udp_) OpenSocket();
    return true;
  }

  // The lower transport's own: what Fast DDS asks of a transport's configuration is its.
  fdrtps::TransportDescriptorInterface* get_configuration() override {
    return low_level_transport_->get_configuration();
  }

  // Fast DDS opens a channel for every destination of every endpoint it matches; the UDP transport
  // then appends the destination to its statistics list after a linear search (4% of the machine's
  // CPU in a grid:20x20 start, at the hubs). Unicast leaves by this transport's own socket: the
  // lower one opens its sender resource once, and only multicast, which it still sends, is noted.
  bool OpenOutputChannel(fdrtps::SendResourceList& resources, const frtps::Locator_t& locator) override {
    const bool unicast = socket_ >= 0 && locator.kind == LOCATOR_KIND_UDPv4 && !IPLocator::isMulticast(locator);
    if (unicast && unicast_channel_open_) return true;  // Fast DDS opens channels under its own lock
    const bool opened = ChainingTransport::OpenOutputChannel(resources, locator);
    if (opened && unicast) unicast_channel_open_ = true;
    return opened;
  }

  bool send(frtps::SenderResource* low, const frtps::octet* bytes, std::uint32_t size,
            frtps::LocatorsIterator* begin, frtps::LocatorsIterator* end, const Clock::time_point& timeout) override {
    const ParticipantNews news = holds_back_ ? ParticipantNewsOf(bytes, size) : ParticipantNews::kNone;
    const bool announcement = news != ParticipantNews::kNone && news != ParticipantNews::kGoodbye;
    if (socket_ < 0) return announcement ? SendHeldBack(low, bytes, size, begin, end, timeout)
                                         : low->send(bytes, size, begin, end, timeout);
    // Fast DDS calls this once per send resource of the transport (one per interface allowed, and
    // multicast ones): unicast goes out once, from the first resource's call.
    const frtps::SenderResource* owner = nullptr;
    unicast_owner_.compare_exchange_strong(owner, low);
    const bool owns_unicast = owner == nullptr || owner == low;
    bool sent = true;
    const auto now = Clock::now();
    for (frtps::LocatorsIterator& at = *begin; at != *end; ++at) {
      const frtps::Locator_t destination = *at;
      if (destination.kind != LOCATOR_KIND_UDPv4) continue;
      if (IPLocator::isMulticast(destination)) {
        OneLocator one(&destination), past(&destination + 1);
        sync::MutexLock lock(multicast_);  // Fast DDS's own path, statistics list and all
        sent = low->send(bytes, size, &one, &past, timeout) && sent;
        continue;
      }
      if (!owns_unicast || (announcement && !DueFor(destination, news, now))) continue;
      sent = SendTo(destination, bytes, size) && sent;
    }
    return sent;
  }

  void receive(fdrtps::TransportReceiverInterface* next, const frtps::octet* bytes, std::uint32_t size,
               const frtps::Locator_t& local, const frtps::Locator_t& remote) override {
    if (ParticipantNewsOf(bytes, size) == ParticipantNews::kGoodbye) return;
    next->OnDataReceived(bytes, size, local, remote);
  }

 private:
  // A socket bound to the first interface the UDP transport allows (the host's own address), or
  // to any: the datagrams leave from the address the peers know.
  void OpenSocket() {
    socket_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (socket_ < 0) return;  // Fast DDS's own path then
    if (udp_->sendBufferSize > 0) {
      const int bytes = static_cast<int>(udp_->sendBufferSize);
      setsockopt(socket_, SOL_SOCKET, SO_SNDBUF, &bytes, sizeof bytes);
    }
    sockaddr_in self{};
    self.sin_family = AF_INET;
    self.sin_addr.s_addr = htonl(INADDR_ANY);
    if (!udp_->interfaceWhiteList.empty())
      inet_pton(AF_INET, udp_->interfaceWhiteList.front().c_str(), &self.sin_addr);
    if (bind(socket_, reinterpret_cast<const sockaddr*>(&self), sizeof self) != 0) {
      close(socket_);
      socket_ = -1;
    }
  }

  bool SendTo(const frtps::Locator_t& destination, const frtps::octet* bytes, std::uint32_t size) const {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(IPLocator::getPhysicalPort(destination)));
    std::memcpy(&to.sin_addr.s_addr, destination.address + 12, 4);
    const ssize_t sent =
        sendto(socket_, bytes, size, MSG_DONTWAIT | MSG_NOSIGNAL, reinterpret_cast<const sockaddr*>(&to), sizeof to);
    // A full buffer drops the datagram, as Fast DDS's non-blocking mode does; a destination that is
    // not listening (a peer not started yet) is no failure of ours either.
    return sent == static_cast<ssize_t>(size) || errno == EAGAIN || errno == ECONNREFUSED;
  }

  // Whether an announcement (or an endpoint announcer's heartbeat) may go to `destination` now; if
  // so, notes that it went.
  bool DueFor(const frtps::Locator_t& destination, ParticipantNews news, Clock::time_point now)
      EXCLUDES(announced_mutex_) {
    std::uint64_t key = static_cast<std::uint64_t>(news);
    key = key << 16 | IPLocator::getPhysicalPort(destination);
    for (int i = 12; i < 16; ++i) key = key << 8 | destination.address[i];
    const auto gap = news == ParticipantNews::kAnnouncement ? options_.announcement_gap : options_.heartbeat_gap;
    sync::MutexLock lock(announced_mutex_);
    auto [at, first] = announced_.try_emplace(key, now);
    if (first) return true;
    if (now - at->second < gap) return false;
    at->second = now;
    return true;
  }

  // Shared memory: the announcement's destinations that are due, through Fast DDS's own path.
  bool SendHeldBack(frtps::SenderResource* low, const frtps::octet* bytes, std::uint32_t size,
                    frtps::LocatorsIterator* begin, frtps::LocatorsIterator* end, const Clock::time_point& timeout) {
    bool sent = true;
    const auto now = Clock::now();
    for (frtps::LocatorsIterator& at = *begin; at != *end; ++at) {
      const frtps::Locator_t destination = *at;
      if (!DueFor(destination, ParticipantNewsOf(bytes, size), now)) continue;
      OneLocator one(&destination), past(&destination + 1);
      sent = low->send(bytes, size, &one, &past, timeout) && sent;
    }
    return sent;
  }

  const std::shared_ptr<fdrtps::UDPv4TransportDescriptor> udp_;
  const WireOptions options_;
  const bool holds_back_;
  int socket_ = -1;
  bool unicast_channel_open_ = false;
  std::atomic<const frtps::SenderResource*> unicast_owner_{nullptr};
  sync::Mutex multicast_;
  sync::Mutex announced_mutex_;
  std::map<std::uint64_t, Clock::time_point> announced_ GUARDED_BY(announced_mutex_);  // by destination
};

fdrtps::TransportInterface* WireTransportDescriptor::create_transport() const { return new WireTransport(*this); }

// Shared memory inside a wire transport, still a shared-memory descriptor to Fast DDS: it looks for
// one by its class (RTPSParticipantImpl: with none, it announces no shared-memory locator, and an
// XML profile with shared memory only found no peer at all).
struct WireSharedMemDescriptor : fdrtps::SharedMemTransportDescriptor {
  WireSharedMemDescriptor(const fdrtps::SharedMemTransportDescriptor& shm, const WireOptions& o)
      : SharedMemTransportDescriptor(shm), options(o) {}
  fdrtps::TransportInterface* create_transport() const override {
    const auto plain = std::make_shared<fdrtps::SharedMemTransportDescriptor>(*this);
    return new WireTransport(WireTransportDescriptor(plain, options));
  }
  WireOptions options;
};

}  // namespace

std::shared_ptr<fdrtps::TransportDescriptorInterface> WireDescriptor(
    std::shared_ptr<fdrtps::TransportDescriptorInterface> low, const WireOptions& options) {
  if (const auto shm = std::dynamic_pointer_cast<fdrtps::SharedMemTransportDescriptor>(low))
    return std::make_shared<WireSharedMemDescriptor>(*shm, options);
  return std::make_shared<WireTransportDescriptor>(std::move(low), options);
}

bool IsWireOverUdp(const std::shared_ptr<fdrtps::TransportDescriptorInterface>& descriptor) {
  const auto wire = std::dynamic_pointer_cast<WireTransportDescriptor>(descriptor);
  return wire && wire->udp;
}

}  // namespace dsr::dds
