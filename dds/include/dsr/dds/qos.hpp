#pragma once
// The QoS of each topic, sized explicitly (Fast DDS's defaults drop samples past 10 instances).
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

namespace dsr::dds {

/// Agent states and source values: the lockstep's hot path.
struct StreamQos {
  bool reliable = false;  ///< best-effort recovers a lost sample from the next one (z_prev)
  int depth = 32;
  /// Fast DDS data sharing (zero-copy pools, a listener thread per reader) rather than the
  /// transport (one receive thread per participant).
  bool data_sharing = true;
  /// A live process sends on its stream at least every 20 ms (its state, or a republish while it
  /// waits); one silent this long is reported lost. Checked by the application: MANUAL_BY_TOPIC
  /// liveliness (AUTOMATIC never reports a SIGKILLed writer in 2.9.1) cost 40% of the lockstep
  /// rate here, since every sample restarts a timer.
  double liveliness_s = 0.8;
};
eprosima::fastdds::dds::DataWriterQos StreamWriterQos(const StreamQos& q);
eprosima::fastdds::dds::DataReaderQos StreamReaderQos(const StreamQos& q);

/// Record batches for the monitor: reliable, deep enough to ride out a busy monitor.
eprosima::fastdds::dds::DataWriterQos RecordWriterQos();
eprosima::fastdds::dds::DataReaderQos RecordReaderQos(int writers);

/// The start barrier and the end: reliable and transient-local, so a late joiner still sees it.
eprosima::fastdds::dds::DataWriterQos ControlWriterQos();
eprosima::fastdds::dds::DataReaderQos ControlReaderQos();

/// The monitor's heartbeat: best-effort, volatile, the newest only (a lost beat is replaced 20 ms on).
eprosima::fastdds::dds::DataWriterQos BeatWriterQos();
eprosima::fastdds::dds::DataReaderQos BeatReaderQos();

}  // namespace dsr::dds
