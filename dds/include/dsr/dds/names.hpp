#pragma once
// The DDS names of a run's topics and types: ours (`dsr/<run id>/state/5`, `dsr_msgs::AgentState`)
// or, with --ros2-names, the names ROS 2 gives a topic and a message on DDS, so ROS 2 tools list
// and echo the run without a bridge. Plain functions, no Fast DDS header.
#include <stdexcept>
#include <string>
#include <vector>

#include "dsr/dds/dds_options.hpp"

namespace dsr::dds {

/// The run id in a topic name any DDS accepts: every '-' and '.' becomes '_'. The DDS
/// specification allows only [A-Za-z0-9_/] in topic names; Fast DDS takes more, Cyclone DDS
/// refuses `dsr/run-1/state/5` ("Bad Parameter"). Runs whose ids map alike share topic names,
/// and their samples are still told apart by the hash of the run id they carry.
inline std::string PortableRunToken(const std::string& run_id) {
  std::string token = run_id;
  for (char& c : token)
    if (c == '-' || c == '.') c = '_';
  return token;
}

/// The run id as one ROS 2 name token: PortableRunToken. ROS 2 names allow only [A-Za-z0-9_] in
/// a token, no token starting with a digit, no "__". Throws std::invalid_argument naming
/// --run-id when the mapped token breaks a rule.
inline std::string Ros2RunToken(const std::string& run_id) {
  const std::string token = PortableRunToken(run_id);
  std::string why;
  if (token.empty() || (token[0] >= '0' && token[0] <= '9'))
    why = "starts with a digit";
  else if (token.find("__") != std::string::npos)
    why = "has two underscores in a row";
  if (!why.empty())
    throw std::invalid_argument("--run-id " + run_id + ": with --ros2-names its ROS 2 name '" + token + "' " + why +
                                ", which ROS 2 names may not; start it with a letter and use single '-', '.' or '_'");
  return token;
}

/// --topics per-receiver: every agent state travels on one topic, `inbox`, each writer in the
/// DDS partitions of its listeners and each inbox reader in its own, so one write reaches exactly
/// the readers of its listeners (one write per step, not one per listener). `receiver` 0 is the
/// source.
inline constexpr const char* kInboxTopic = "inbox";
inline std::string InboxPartition(int receiver) {
  return receiver == 0 ? "source" : "agent-" + std::to_string(receiver);
}

/// "inbox in agent-2, agent-4": a topic and its partitions, for messages.
inline std::string Described(const std::string& topic, const std::vector<std::string>& partitions) {
  std::string text = topic;
  for (size_t i = 0; i < partitions.size(); ++i) text += (i == 0 ? " in " : ", ") + partitions[i];
  return text;
}

/// The topic names of a run.
enum class Naming {
  kFastDds,   ///< `dsr/<run id>/state/5`: any run id
  kPortable,  ///< `dsr/<PortableRunToken>/state/5`: what every DDS accepts (--interop)
  kRos2,      ///< `rt/dsr/<Ros2RunToken>/state/agent_5`: ROS 2's mapping (--ros2-names)
};

inline Naming NamingOf(const DdsOptions& options) {
  if (options.ros2_names) return Naming::kRos2;
  return options.portable_names ? Naming::kPortable : Naming::kFastDds;
}

/// The DDS topic name of `suffix` (`state/5`, `control/up`, `inbox`) in run `run_id`.
/// For ROS 2 each all-digit token, an agent id, is written `agent_<I>` (a ROS 2 token may not
/// start with a digit): `rt/dsr/run_1/state/agent_5`, shown by ROS 2 tools as
/// `/dsr/run_1/state/agent_5`.
inline std::string TopicName(const std::string& run_id, const std::string& suffix, Naming naming) {
  if (naming == Naming::kFastDds) return "dsr/" + run_id + "/" + suffix;
  if (naming == Naming::kPortable) return "dsr/" + PortableRunToken(run_id) + "/" + suffix;
  std::string name = "rt/dsr/" + Ros2RunToken(run_id);
  size_t start = 0;
  while (start <= suffix.size()) {
    size_t end = suffix.find('/', start);
    if (end == std::string::npos) end = suffix.size();
    const std::string token = suffix.substr(start, end - start);
    const bool agent_id = !token.empty() && token.find_first_not_of("0123456789") == std::string::npos;
    name += "/" + (agent_id ? "agent_" + token : token);
    start = end + 1;
  }
  return name;
}

/// The DDS type name ROS 2 gives message `X` of package dsr_msgs: `dsr_msgs::AgentState` (as
/// fastddsgen names our IDL's types) becomes `dsr_msgs::msg::dds_::AgentState_`.
inline std::string Ros2TypeName(const std::string& dds_type) {
  const std::string package = "dsr_msgs::";
  if (dds_type.rfind(package, 0) != 0) throw std::logic_error("not a dsr_msgs type: " + dds_type);
  return package + "msg::dds_::" + dds_type.substr(package.size()) + "_";
}

}  // namespace dsr::dds
