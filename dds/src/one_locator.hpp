#pragma once
// One destination as the iterator range a Fast DDS sender resource takes: the wire and impaired
// transports send a datagram to each destination on its own. Include after the Fast DDS
// transport headers (ChainingTransport.h first: 2.9's locator headers compile only in its order).
#include <fastdds/rtps/common/LocatorsIterator.hpp>
#include <fastdds/rtps/common/Locator.h>

namespace dsr::dds::detail {

class OneLocator : public eprosima::fastdds::rtps::LocatorsIterator {
 public:
  explicit OneLocator(const eprosima::fastrtps::rtps::Locator_t* at) : at_(at) {}
  LocatorsIterator& operator++() override {
    ++at_;
    return *this;
  }
  bool operator==(const LocatorsIterator& other) const override {
    return at_ == static_cast<const OneLocator&>(other).at_;
  }
  bool operator!=(const LocatorsIterator& other) const override { return !(*this == other); }
  const eprosima::fastrtps::rtps::Locator_t& operator*() const override { return *at_; }

 private:
  const eprosima::fastrtps::rtps::Locator_t* at_;
};

}  // namespace dsr::dds::detail
