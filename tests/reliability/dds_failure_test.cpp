// A sample callback that throws must not end the process from inside a DDS receive thread (as
// a Fast DDS shared-memory lock held by a SIGKILLed peer throws): the participant keeps the
// first failure, names the topic, and wakes its waiters so the node stops on it.
#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <string>

#include "dsr/dds/endpoints.hpp"
#include "dsr/dds/participant.hpp"
#include "dsr/dds/qos.hpp"
#include "dsr/support/domain_lease.hpp"
#include "dsr_messages.h"
#include "dsr_messagesPubSubTypes.h"

namespace dsr::test {
namespace {

using namespace std::chrono_literals;

TEST(DdsFailure, AThrowingSampleCallbackIsReportedOnceNamingItsTopic) {
  const support::DomainLease lease;  // this test's own domain and run id
  dds::DdsOptions options;
  options.domain = lease.domain();
  options.run_id = lease.RunId("dds-failure");
  options.transport = dds::Transport::kShm;
  options.discovery = dds::Discovery::kSimple;
  options.participants = 1;
  dds::Participant participant(options, "dds-failure-test");
  int calls = 0;
  dds::Reader<dsr_msgs::AgentStatePubSubType> reader(
      participant, "inbox/1", dds::StreamReaderQos({}), [&](const dsr_msgs::AgentState& s) {
        ++calls;
        throw std::runtime_error("refused step " + std::to_string(s.step()));
      });
  dds::Writer<dsr_msgs::AgentStatePubSubType> writer(participant, "inbox/1", dds::StreamWriterQos({}));
  participant.Enable();
  ASSERT_TRUE(participant.signal().WaitUntil([&] { return writer.matched() == 1 && reader.matched() == 1; }, 10s));
  EXPECT_FALSE(participant.failure().has_value());

  dsr_msgs::AgentState sample;
  for (long long k : {7, 8}) {
    sample.step(k);
    ASSERT_TRUE(writer.Write(sample));
    ASSERT_TRUE(participant.signal().WaitUntil([&] { return participant.failure().has_value(); }, 10s));
  }
  EXPECT_EQ(*participant.failure(), "taking a sample of inbox/1 failed: refused step 7");  // the first kept
}

}  // namespace
}  // namespace dsr::test
