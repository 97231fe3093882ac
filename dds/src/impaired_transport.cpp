#include "dsr/dds/impaired_transport.hpp"

// ChainingTransport.h first: Fast DDS 2.9's locator headers compile only in its include order.
#include <fastdds/rtps/transport/ChainingTransport.h>
#include <fastdds/rtps/network/SenderResource.h>
#include <fastdds/rtps/transport/ChainingTransportDescriptor.h>
#include <fastdds/rtps/transport/TransportReceiverInterface.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <thread>

#include "dsr/core/number_format.hpp"
#include "one_locator.hpp"

namespace dsr::dds {

void ImpairedTraffic::Impair(const EntityId& writer) {
  sync::MutexLock lock(mutex_);
  writers_.push_back(writer);
}

bool ImpairedTraffic::Any() const {
  sync::MutexLock lock(mutex_);
  return !writers_.empty();
}

bool ImpairedTraffic::Carries(const std::uint8_t* datagram, std::size_t size) const {
  sync::MutexLock lock(mutex_);
  return !writers_.empty() && CarriesDataOf(datagram, size, writers_);
}

void ImpairedTraffic::Count(const DatagramFate& fate) {
  ++fates_;
  if (fate.dropped)
    ++dropped_;
  else
    delay_us_ += static_cast<std::uint64_t>(fate.delay_ms * 1000.0 + 0.5);
}

std::string ImpairedTraffic::Account() const {
  const std::uint64_t fates = fates_.load(), dropped = dropped_.load();
  const double sent = static_cast<double>(fates - dropped);
  return std::to_string(fates) + " state datagrams to a destination: " + std::to_string(dropped) + " dropped (" +
         FormatShort(fates ? 100.0 * static_cast<double>(dropped) / static_cast<double>(fates) : 0.0) +
         "%), the others sent after " + FormatShort(sent > 0 ? static_cast<double>(delay_us_.load()) / sent / 1000.0 : 0.0) +
         " ms on average";
}

namespace {

namespace frtps = eprosima::fastrtps::rtps;
namespace fdrtps = eprosima::fastdds::rtps;
using Clock = std::chrono::steady_clock;

using detail::OneLocator;

bool SendTo(frtps::SenderResource& low, const frtps::octet* bytes, std::uint32_t size,
            const frtps::Locator_t& destination, Clock::time_point timeout) {
  OneLocator begin(&destination);
  OneLocator end(&destination + 1);
  return low.send(bytes, size, &begin, &end, timeout);
}

// A datagram held for one destination until it is due.
struct Held {
  Clock::time_point due;
  std::uint64_t order;  // equal due times leave in the order they came
  frtps::SenderResource* low;
  std::vector<frtps::octet> bytes;
  frtps::Locator_t destination;
};
bool LeavesLater(const Held& a, const Held& b) { return a.due != b.due ? a.due > b.due : a.order > b.order; }

struct ImpairedTransportDescriptor : fdrtps::ChainingTransportDescriptor {
  ImpairedTransportDescriptor(std::shared_ptr<fdrtps::TransportDescriptorInterface> udp,
                              const TransportImpairment& impairment_of, std::uint64_t participant,
                              std::shared_ptr<ImpairedTraffic> traffic_of)
      : ChainingTransportDescriptor(std::move(udp)),
        impairment(impairment_of),
        participant_id(participant),
        traffic(std::move(traffic_of)) {}
  fdrtps::TransportInterface* create_transport() const override;

  TransportImpairment impairment;
  std::uint64_t participant_id;
  std::shared_ptr<ImpairedTraffic> traffic;
};

// Fast DDS hands every outgoing datagram to a send resource of the transport. This transport wraps
// the UDPv4 transport's resources in its own (ChainingTransport's would outlive nothing we could
// hook), so that a resource going away also takes the datagrams held for it. One mutex covers the
// dice, the queue and every send through the lower transport: Fast DDS sends on a transport from
// one thread at a time (under its participant's send lock), and its UDP transport keeps per-locator
// statistics that are not thread-safe, so the delay thread must not send beside it.
class ImpairedTransport : public fdrtps::ChainingTransport {
 public:
  explicit ImpairedTransport(const ImpairedTransportDescriptor& descriptor)
      : ChainingTransport(descriptor),
        dice_(descriptor.impairment, descriptor.participant_id),
        traffic_(descriptor.traffic),
        thread_([this] { DelayLoop(); }) {}

  ~ImpairedTransport() override {
    {
      sync::MutexLock lock(mutex_);
      stopping_ = true;
    }
    wake_.NotifyAll();
    thread_.join();
  }

  bool OpenOutputChannel(fdrtps::SendResourceList& resources, const frtps::Locator_t& locator) override
      EXCLUDES(mutex_);

  // The UDPv4 transport's own: what Fast DDS asks of a transport's configuration is the UDP one's.
  fdrtps::TransportDescriptorInterface* get_configuration() override {
    return low_level_transport_->get_configuration();
  }

  bool send(frtps::SenderResource* low, const frtps::octet* bytes, std::uint32_t size,
            frtps::LocatorsIterator* begin, frtps::LocatorsIterator* end, const Clock::time_point& timeout) override
      EXCLUDES(mutex_);

  void receive(fdrtps::TransportReceiverInterface* next, const frtps::octet* bytes, std::uint32_t size,
               const frtps::Locator_t& local, const frtps::Locator_t& remote) override {
    next->OnDataReceived(bytes, size, local, remote);  // only what this process sends is impaired
  }

  /// `low` is going away: what is held for it is dropped.
  void Forget(const frtps::SenderResource* low) EXCLUDES(mutex_) {
    sync::MutexLock lock(mutex_);
    held_.erase(std::remove_if(held_.begin(), held_.end(), [&](const Held& h) { return h.low == low; }),
                held_.end());
    std::make_heap(held_.begin(), held_.end(), LeavesLater);
  }

 private:
  void DelayLoop() EXCLUDES(mutex_);
  double SecondsSinceFirst() const REQUIRES(mutex_) {
    return std::chrono::duration<double>(Clock::now() - *first_impaired_).count();
  }

  sync::Mutex mutex_;
  sync::CondVar wake_;
  ImpairmentDice dice_ GUARDED_BY(mutex_);
  std::vector<Held> held_ GUARDED_BY(mutex_);  // a heap, the next due first
  std::uint64_t order_ GUARDED_BY(mutex_) = 0;
  bool stopping_ GUARDED_BY(mutex_) = false;
  // The first impaired datagram's time: the origin of --impair's phases (";at=S,..."), about the
  // run's GO in every process (an agent's first state, the source's first Zs).
  std::optional<Clock::time_point> first_impaired_ GUARDED_BY(mutex_);
  std::shared_ptr<ImpairedTraffic> traffic_;
  std::thread thread_;  // last: it starts once everything above is built
};

// The UDPv4 transport's send resource, behind this transport's send.
class ImpairedSenderResource : public frtps::SenderResource {
 public:
  ImpairedSenderResource(ImpairedTransport& transport, std::unique_ptr<frtps::SenderResource> low)
      : SenderResource(transport.kind()), transport_(transport), low_(std::move(low)) {
    send_lambda_ = [this](const frtps::octet* bytes, std::uint32_t size, frtps::LocatorsIterator* begin,
                          frtps::LocatorsIterator* end, const Clock::time_point& timeout) {
      return transport_.send(low_.get(), bytes, size, begin, end, timeout);
    };
  }
  ~ImpairedSenderResource() override { transport_.Forget(low_.get()); }
  void add_locators_to_list(frtps::LocatorList_t& locators) const override { low_->add_locators_to_list(locators); }

 private:
  ImpairedTransport& transport_;
  std::unique_ptr<frtps::SenderResource> low_;
};

bool ImpairedTransport::OpenOutputChannel(fdrtps::SendResourceList& resources, const frtps::Locator_t& locator) {
  sync::MutexLock lock(mutex_);  // opening touches the statistics that sending does
  const size_t before = resources.size();
  const bool opened = low_level_transport_->OpenOutputChannel(resources, locator);
  for (size_t i = before; i < resources.size(); ++i) {
    std::unique_ptr<frtps::SenderResource> low = std::move(resources[i]);
    resources[i] = std::make_unique<ImpairedSenderResource>(*this, std::move(low));
  }
  return opened;
}

bool ImpairedTransport::send(frtps::SenderResource* low, const frtps::octet* bytes, std::uint32_t size,
                             frtps::LocatorsIterator* begin, frtps::LocatorsIterator* end,
                             const Clock::time_point& timeout) {
  bool sent = true;
  bool earlier = false;
  {  // the lock's scope: the delay thread is woken after it
    sync::MutexLock lock(mutex_);
    if (!traffic_->Carries(bytes, size)) return low->send(bytes, size, begin, end, timeout);
    if (!first_impaired_) first_impaired_ = Clock::now();  // --impair's later phases count from here
    // Each destination is its own link: its own loss draw and its own delay.
    for (frtps::LocatorsIterator& at = *begin; at != *end; ++at) {
      const frtps::Locator_t destination = *at;
      if (!low_level_transport_->IsLocatorSupported(destination)) continue;
      const DatagramFate fate = dice_.Next(SecondsSinceFirst());
      traffic_->Count(fate);
      if (fate.dropped) continue;  // lost on the way: for Fast DDS it was sent
      if (fate.delay_ms <= 0.0) {
        sent = SendTo(*low, bytes, size, destination, timeout) && sent;
        continue;
      }
      const auto due = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double, std::milli>(fate.delay_ms));
      earlier = earlier || held_.empty() || due < held_.front().due;
      held_.push_back(Held{due, order_++, low, std::vector<frtps::octet>(bytes, bytes + size), destination});
      std::push_heap(held_.begin(), held_.end(), LeavesLater);
    }
  }
  if (earlier) wake_.NotifyOne();
  return sent;
}

void ImpairedTransport::DelayLoop() {
  // How long a held datagram's send may block: UDP on loopback does not, unless its buffer is full.
  constexpr auto kSendLimit = std::chrono::milliseconds(100);
  constexpr auto kIdleLook = std::chrono::seconds(1);  // every wait has a timeout
  sync::MutexLock lock(mutex_);
  while (!stopping_) {
    if (held_.empty()) {
      wake_.WaitUntil(mutex_, Clock::now() + kIdleLook);
      continue;
    }
    const auto now = Clock::now();
    const Clock::time_point next = held_.front().due;  // a copy: the heap changes while we wait
    if (next > now) {
      wake_.WaitUntil(mutex_, next);
      continue;
    }
    std::pop_heap(held_.begin(), held_.end(), LeavesLater);
    Held due = std::move(held_.back());
    held_.pop_back();
    SendTo(*due.low, due.bytes.data(), static_cast<std::uint32_t>(due.bytes.size()), due.destination,
           now + kSendLimit);
  }
}

fdrtps::TransportInterface* ImpairedTransportDescriptor::create_transport() const {
  return new ImpairedTransport(*this);
}

}  // namespace

std::shared_ptr<fdrtps::TransportDescriptorInterface> ImpairedDescriptor(
    std::shared_ptr<fdrtps::TransportDescriptorInterface> udp, const TransportImpairment& impairment,
    std::uint64_t participant_id, std::shared_ptr<ImpairedTraffic> traffic) {
  return std::make_shared<ImpairedTransportDescriptor>(std::move(udp), impairment, participant_id,
                                                       std::move(traffic));
}

}  // namespace dsr::dds
