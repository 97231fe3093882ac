#include "dsr/node/custody_publisher.hpp"

#include "dsr/dds/qos.hpp"

namespace dsr::node {

void CustodyPublisher::Publish(std::uint32_t pause, std::uint32_t agent, const HeldState& held) {
  dsr_msgs::Custody c;
  c.run_id(participant_.run_hash());
  c.pause(pause);
  c.agent(agent);
  c.holder(static_cast<std::uint32_t>(held.holder));
  c.held(held.any);
  c.step(held.state.k);
  c.z(held.state.z);
  c.z_prev(held.state.z_prev);
  c.v_prev(held.state.v_prev);
  c.first(held.first);
  c.values().assign(held.values.begin(), held.values.end());
  if (!writer_)
    writer_ = std::make_unique<dds::Writer<dsr_msgs::CustodyPubSubType>>(participant_, "custody", dds::ControlWriterQos());
  writer_->Write(c);
}

}  // namespace dsr::node
