#pragma once
// The QoS of each topic, sized explicitly (Fast DDS's defaults drop samples past 10 instances).
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "dsr/dds/dds_options.hpp"

namespace dsr::dds {

/// The QoS of agent states and source values (StreamQos, in dds_options.hpp).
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
