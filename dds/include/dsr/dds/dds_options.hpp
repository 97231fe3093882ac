#pragma once
// How a process joins the DDS network and sends its streams: plain settings, no Fast DDS header.
// Their enums and defaults are the plain layer's (dsr/config/run_settings.hpp), which the
// command-line table parses into.
#include <optional>
#include <string>
#include <vector>

#include "dsr/config/run_settings.hpp"
#include "dsr/core/transport_impairment.hpp"
#include "dsr/dds/placement.hpp"

namespace dsr::dds {

/// Transports of the safe default participant, and how participants find each other: plain
/// settings (dsr/config/run_settings.hpp), which the command line parses into.
using Transport = config::Transport;
using Discovery = config::Discovery;

/// How a process joins the DDS network. The defaults here are the command line's defaults.
struct DdsOptions {
  int domain = config::DdsDefaults::kDomain;
  std::string run_id = config::DdsDefaults::kRunId;
  /// Optional Fast DDS XML file. Its participant profile "dsr_participant" (or its default
  /// profile) replaces the safe default below.
  std::string profile_file;
  Transport transport = Transport::kShmUdp;  ///< of the safe default
  /// Participants expected on this host: sizes unicast discovery (maxInitialPeersRange).
  int participants = 32;
  Discovery discovery = config::DdsDefaults::kDiscovery;
  /// UDP port of the discovery server on 127.0.0.1; 0 derives one from the domain and run id.
  int discovery_port = config::DdsDefaults::kDiscoveryPort;
  /// kGraph: the RTPS participant ids this participant announces itself to. Empty: every id
  /// below `participants`. Set by the programs from the graph (WithPeers).
  std::vector<int> peers;
  /// kGraph over several hosts (--placement): every participant id's IPv4 address. This
  /// participant binds its own and announces itself to its peers' at their well-known ports.
  /// Empty: every participant on 127.0.0.1.
  Placement placement;
  /// kGraph: the source and the monitor take one participant per block of this many agents
  /// (protocol::ParticipantLayout); 0: one each. Every process of a run must be given the same.
  int agents_per_hub = config::DdsDefaults::kAgentsPerHub;
  /// This participant is the discovery server (the source, with discovery kServer).
  bool discovery_server = false;
  /// The RTPS participant id, which fixes its well-known ports: the source 0, agent I is I, the
  /// monitor n + 1. -1 lets Fast DDS probe for a free one, which gives up after 100 tries and
  /// leaves the 101st participant on a host deaf, with no receive port at all (seen at 102).
  int participant_id = -1;
  /// Added to participant_id and to every id of `peers`: where this run's block of ids starts on
  /// this host under --discovery graph (PortClaim), so that two runs share a domain.
  int first_id = 0;
  /// The file of that claim: a process holding it open belongs to this run.
  std::string claim_file;
  /// The first of the claim's spare ids, past the run's layout (relative, like participant_id):
  /// a second process of one identity, whose own ports a live process of the run holds, starts
  /// there. Fast DDS 2.9 moves a participant whose port is taken to the next id's ports, which
  /// would be a peer's that has not started yet. -1: none.
  int spare_id = -1;
  /// DDS Security: a directory made by security/make-security.sh, or "" for none.
  std::string secure_dir;
  /// Whose certificate and permissions under secure_dir: agent-<I>, source or monitor.
  std::string identity;
  /// --impair: the DATA of this participant's state and source writers goes through an impaired
  /// transport wrapped around UDPv4 (docs/impairments.md). Needs UDPv4 transports only.
  std::optional<TransportImpairment> impairment;
  /// --interop: topic names every DDS accepts (names.hpp: '-' and '.' of the run id as '_').
  bool portable_names = false;
  /// --ros2-names: ROS 2's names (names.hpp): topics `rt/dsr/<run>/...`, types
  /// `dsr_msgs::msg::dds_::X_`.
  bool ros2_names = false;
};

/// Agent states and source values: the lockstep's hot path.
struct StreamQos {
  bool reliable = false;  ///< best-effort recovers a lost sample from the next one (z_prev)
  int depth = 32;
  /// Fast DDS data sharing (zero-copy pools, a listener thread per reader) rather than the
  /// transport (one receive thread per participant).
  bool data_sharing = config::DdsDefaults::kDataSharing;
  /// A live process sends on its stream at least every 20 ms (its state, or a republish while it
  /// waits); one silent this long is reported lost. Checked by the application: MANUAL_BY_TOPIC
  /// liveliness (AUTOMATIC never reports a SIGKILLed writer in 2.9.1) cost 40% of the lockstep
  /// rate here, since every sample restarts a timer.
  double liveliness_s = config::DdsDefaults::kLivelinessS;
};

}  // namespace dsr::dds
