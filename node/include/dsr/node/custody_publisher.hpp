#pragma once
// What a listener publishes of a lost agent under --on-fault wait.
#include <cstdint>
#include <memory>

#include "dsr/core/custody.hpp"
#include "dsr/dds/endpoints.hpp"
#include "dsr/dds/participant.hpp"
#include "dsr_messagesPubSubTypes.h"

namespace dsr::node {

/// What a listener publishes of a lost agent (--on-fault wait), on topic `custody`. The writer
/// is created at the first Publish: a run without faults never pays for it. Creating an entity
/// waits for DDS threads, so never call Publish under a lock that their callbacks take.
/// Transient-local: the resumed agent comes later.
class CustodyPublisher {
 public:
  explicit CustodyPublisher(dds::Participant& participant) : participant_(participant) {}
  /// What this process holds of agent `agent`, for pause number `pause`.
  void Publish(std::uint32_t pause, std::uint32_t agent, const HeldState& held);

 private:
  dds::Participant& participant_;
  std::unique_ptr<dds::Writer<dsr_msgs::CustodyPubSubType>> writer_;
};

}  // namespace dsr::node
