#include "dsr/dds/serialized_transport.hpp"

// ChainingTransport.h first: Fast DDS 2.9's locator headers compile only in its include order.
#include <fastdds/rtps/transport/ChainingTransport.h>
#include <fastdds/rtps/network/SenderResource.h>
#include <fastdds/rtps/transport/ChainingTransportDescriptor.h>
#include <fastdds/rtps/transport/TransportReceiverInterface.h>

#include <mutex>

namespace dsr::dds {

namespace {

namespace frtps = eprosima::fastrtps::rtps;
namespace fdrtps = eprosima::fastdds::rtps;

struct SerializedTransportDescriptor : fdrtps::ChainingTransportDescriptor {
  explicit SerializedTransportDescriptor(std::shared_ptr<fdrtps::TransportDescriptorInterface> udp)
      : ChainingTransportDescriptor(std::move(udp)) {}
  fdrtps::TransportInterface* create_transport() const override;
};

class SerializedTransport : public fdrtps::ChainingTransport {
 public:
  explicit SerializedTransport(const SerializedTransportDescriptor& descriptor) : ChainingTransport(descriptor) {}

  bool OpenOutputChannel(fdrtps::SendResourceList& resources, const frtps::Locator_t& locator) override {
    std::lock_guard<std::mutex> lock(mutex_);
    return ChainingTransport::OpenOutputChannel(resources, locator);
  }

  // The UDPv4 transport's own: what Fast DDS asks of a transport's configuration is the UDP one's.
  fdrtps::TransportDescriptorInterface* get_configuration() override {
    return low_level_transport_->get_configuration();
  }

  bool send(frtps::SenderResource* low, const frtps::octet* bytes, std::uint32_t size,
            frtps::LocatorsIterator* begin, frtps::LocatorsIterator* end,
            const std::chrono::steady_clock::time_point& timeout) override {
    std::lock_guard<std::mutex> lock(mutex_);
    return low->send(bytes, size, begin, end, timeout);
  }

  void receive(fdrtps::TransportReceiverInterface* next, const frtps::octet* bytes, std::uint32_t size,
               const frtps::Locator_t& local, const frtps::Locator_t& remote) override {
    next->OnDataReceived(bytes, size, local, remote);
  }

 private:
  std::mutex mutex_;  // the UDP transport's statistics: every channel opened and every send
};

fdrtps::TransportInterface* SerializedTransportDescriptor::create_transport() const {
  return new SerializedTransport(*this);
}

}  // namespace

std::shared_ptr<fdrtps::TransportDescriptorInterface> SerializedDescriptor(
    std::shared_ptr<fdrtps::TransportDescriptorInterface> udp) {
  return std::make_shared<SerializedTransportDescriptor>(std::move(udp));
}

}  // namespace dsr::dds
