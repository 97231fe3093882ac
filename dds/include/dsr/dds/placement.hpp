#pragma once
// Which host each process of a run lives on, for --discovery graph over several hosts: one file a
// user writes once and gives every process (--placement FILE). Under graph discovery every
// participant has fixed ports (participant_ids.hpp), so an address per participant is all a
// process needs to announce itself to its peers on other hosts. No Fast DDS header.
//
//   # ADDRESS  WHO...   (WHO: source, monitor, an agent id I, or a range I-J)
//   10.0.0.1   source monitor 1-200
//   10.0.0.2   201-400
#include <istream>
#include <string>
#include <vector>

namespace dsr::protocol {
class ParticipantLayout;
}

namespace dsr::dds {

/// The IPv4 address of every participant id of a run of `agents` agents: the source 0, agent I
/// at I, the monitor n + 1 and a monitor joining beside it n + 2 (on the monitor's host).
struct Placement {
  std::vector<std::string> address_of;  ///< by participant id; empty: every process on 127.0.0.1
  int agents = 0;

  /// The hubs' further participants (blocks 1 and up) on their first participant's host.
  void PlaceHubParticipants(const protocol::ParticipantLayout& layout);

  bool empty() const { return address_of.empty(); }
  /// More than one address: the run spans hosts.
  bool SpansHosts() const;
  /// The addresses, each once, in the order of their first participant.
  std::vector<std::string> Hosts() const;
};

/// Reads a placement of `agents` agents from `in`; `file` names it in errors. Every agent, the
/// source and the monitor must be placed exactly once. Throws std::invalid_argument as
/// "FILE:LINE: what is wrong" (or "FILE: who has no host").
Placement ParsePlacement(std::istream& in, const std::string& file, int agents);
/// The same, from the file `path`.
Placement ReadPlacement(const std::string& path, int agents);

/// Who participant `id` of a run without hub blocks is, in words: "the source", "agent 7", "the monitor".
std::string WhoIs(int id, int agents);

}  // namespace dsr::dds
