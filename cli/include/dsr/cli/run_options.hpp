#pragma once
// The options of a distributed run, as one table. CommandLine declares them for every program
// (dsr-sim accepts and ignores them, so one INI file serves every program); RunOptionTable::From
// reads them back through the same rows, typed and checked, as the plain config::RunSettings
// that config::NodeOptionsFrom takes.
#include <optional>
#include <string>

#include "dsr/cli/option_table.hpp"
#include "dsr/config/run_settings.hpp"
#include "dsr/core/transport_impairment.hpp"

namespace dsr::cli {

/// --cpu-affinity: none, auto or a list of CPUs.
struct CpuList {
  const char* name;
  const char* fallback;
  const char* help;

  void Declare(po::options_description& into) const;
  /// `text` with `cpus` CPUs online; else "--cpu-affinity: expected none, auto or CPUs in 0..N-1,
  /// got 'text'".
  config::CpuAffinity Parse(const std::string& text, long cpus) const;
  config::CpuAffinity From(const CommandLine& cli, long cpus) const {
    return ReadAt(cli, name, [&] { return Parse(cli.get<std::string>(name), cpus); });
  }
};

/// --impair: loss, delay and jitter of the state and source datagrams this process sends.
struct ImpairSpec {
  const char* name;
  const char* help;

  void Declare(po::options_description& into) const;
  /// None when not given; else the spec parsed, or "--impair: ..." naming what is wrong.
  std::optional<TransportImpairment> Parse(const std::string& text) const;
  std::optional<TransportImpairment> From(const CommandLine& cli) const;
};

/// Every distributed-run option, in the order of --help.
struct RunOptionTable {
  Number<int> domain;
  Text run_id;
  Text dds_profile;
  Choice<config::Transport> transport;
  Choice<config::Discovery> discovery;
  Number<int> discovery_port;
  Text placement;
  Number<int> agents_per_hub;
  Choice<config::Topics> topics;
  Flag reliable;
  Seconds timeout;
  Seconds liveliness;
  Choice<config::OnFault> on_fault;
  Seconds wait_timeout;
  Seconds ready_timeout;
  Flag no_monitor;
  Flag require_monitor;
  Choice<config::Delivery> delivery;
  Choice<config::Mode> mode;
  Number<int> rt_priority;
  Choice<config::RtWrite> rt_write;
  Text secure;
  Choice<config::Scheduling> scheduling;
  CpuList cpu_affinity;
  Choice<config::CodeLayout> code_layout;
  ImpairSpec impair;
  Flag interop;
  Flag ros2_names;

  /// Declares every row, in the order above.
  void Declare(po::options_description& into) const;
  /// Every row read back, typed and checked, with which options were given.
  config::RunSettings From(const CommandLine& cli) const;
};

/// The table. The defaults of settings that belong to the DDS layer (domain, run id, transport,
/// discovery, stream QoS) are those of config::DdsOptions and config::StreamQos; the table owns the rest.
const RunOptionTable& RunOptions();

}  // namespace dsr::cli
