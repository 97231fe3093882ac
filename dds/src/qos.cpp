#include "dsr/dds/qos.hpp"

#include <algorithm>

namespace dsr::dds {

namespace fdds = eprosima::fastdds::dds;

namespace {

// Data sharing only where it pays, on the per-step streams. Fast DDS 2.9's data-sharing reader
// can spin forever once it rejects a sample (fixed upstream in 2026, not in 2.9: eProsima/Fast-DDS
// PR 6490), hanging even its own deletion; the low-rate topics travel by transport instead.
template <typename Qos>
void NoDataSharing(Qos& qos) {
  qos.data_sharing().off();
}

template <typename Qos>
void KeepLast(Qos& qos, int depth, int samples) {
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = depth;
  qos.resource_limits().max_instances = 1;
  qos.resource_limits().max_samples_per_instance = samples;
  qos.resource_limits().max_samples = samples;
  // Limits sized for the worst case, memory allocated as needed: preallocating a deep history
  // costs every process megabytes it never uses.
  qos.resource_limits().allocated_samples = std::min(depth, 16);
}

// A reliable writer repairs a lost sample only after its next heartbeat, every 3 s by default:
// on the start barrier and the record that is the run's whole latency budget.
void FastRepair(fdds::DataWriterQos& qos) {
  qos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100000000);
}

}  // namespace

fdds::DataWriterQos StreamWriterQos(const StreamQos& q) {
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  if (!q.data_sharing) qos.data_sharing().off();
  qos.reliability().kind = q.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  KeepLast(qos, q.depth, q.depth);
  qos.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  if (q.reliable) FastRepair(qos);
  return qos;
}

fdds::DataReaderQos StreamReaderQos(const StreamQos& q) {
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  if (!q.data_sharing) qos.data_sharing().off();
  qos.reliability().kind = q.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  KeepLast(qos, q.depth, q.depth);
  return qos;
}

fdds::DataWriterQos RecordWriterQos() {
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  KeepLast(qos, 256, 256);  // 16k steps of slack for a busy monitor
  qos.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
  FastRepair(qos);
  NoDataSharing(qos);
  return qos;
}

fdds::DataReaderQos RecordReaderQos(int writers) {
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  // One unkeyed topic written by every agent: the history is shared, so size it for all.
  const int depth = 64 * (writers + 1);
  KeepLast(qos, depth, depth);
  NoDataSharing(qos);
  return qos;
}

fdds::DataWriterQos ControlWriterQos() {
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  KeepLast(qos, 16, 16);
  FastRepair(qos);
  NoDataSharing(qos);
  return qos;
}

fdds::DataReaderQos ControlReaderQos() {
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  KeepLast(qos, 4096, 4096);
  NoDataSharing(qos);
  return qos;
}

fdds::DataWriterQos BeatWriterQos() {
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  qos.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  KeepLast(qos, 1, 1);
  NoDataSharing(qos);
  return qos;
}

fdds::DataReaderQos BeatReaderQos() {
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  KeepLast(qos, 4, 4);  // two monitors side by side each keep their newest
  NoDataSharing(qos);
  return qos;
}

}  // namespace dsr::dds
