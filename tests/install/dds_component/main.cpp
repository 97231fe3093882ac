// Links the installed DDS layer (QoS of the record topic), its message types and its version.
#include <cstdio>

#include "dsr/dds/qos.hpp"
#include "dsr/dds/version.hpp"
#include "dsr_messages.h"

int main() {
  const auto qos = dsr::dds::RecordReaderQos(9);
  dsr_msgs::AgentState state;
  state.step(7);
  std::printf("DsrConsensus::dds %s: record reader depth %d, state step %lld\n",
              dsr::dds::VersionWithFastDds().c_str(), qos.history().depth,
              static_cast<long long>(state.step()));
  return 0;
}
