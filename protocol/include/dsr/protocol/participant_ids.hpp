#pragma once
// Who is who on the RTPS wire: every process of a run has fixed participant ids, which fix their
// well-known ports (7400 + 250 domain + 10 + 2 id), so a process can name the participants it
// talks to before any of them has started. Pure: no DDS.
//
// The source and the monitor ("the hubs") talk to every agent. One DDS participant that every
// agent discovers does work that grows with n at each new match, and Fast DDS 2.9 caps some of a
// participant's per-remote state (the secure handshake's stateless writer keeps 100 samples): so
// above `per_hub` agents each hub takes one participant per block of `per_hub` agents, in one
// process, and an agent talks to its block's participant of each hub.
#include <string>
#include <vector>

#include "dsr/core/graph.hpp"

namespace dsr::protocol {

/// The source's first participant (and the run's coordinator).
constexpr int kSourceParticipant = 0;
/// Agent I's participant id is I.
inline int AgentParticipant(int agent) { return agent; }

/// The processes that talk to every agent.
enum class Hub { kSource, kMonitor, kJoiningMonitor };

/// The hubs' participants that a run of `agents` agents has:
///   block 0: the source 0, the monitor n + 1, a monitor joining beside it (--join) n + 2;
///   block b >= 1: the source n + 3 b, the monitor n + 3 b + 1, the joining monitor n + 3 b + 2.
/// Agents 1..per_hub are block 0, the next per_hub block 1, and so on.
class ParticipantLayout {
 public:
  /// `per_hub` agents per hub participant; 0 (or at least `agents`): one participant per hub.
  ParticipantLayout(int agents, int per_hub);

  int agents() const { return agents_; }
  /// How many participants each hub has (the blocks): 1 unless the run has more than per_hub agents.
  int blocks() const { return blocks_; }
  int BlockOf(int agent) const { return blocks_ == 1 ? 0 : (agent - 1) / per_hub_; }
  /// The agents of block `block`: first .. last.
  int FirstAgentOf(int block) const;
  int LastAgentOf(int block) const;
  int Source(int block) const { return block == 0 ? kSourceParticipant : agents_ + 3 * block; }
  int Monitor(bool joining, int block) const {
    return (block == 0 ? agents_ + 1 : agents_ + 3 * block + 1) + (joining ? 1 : 0);
  }
  int Of(Hub hub, int block) const {
    return hub == Hub::kSource ? Source(block) : Monitor(hub == Hub::kJoiningMonitor, block);
  }
  /// How many participant ids the layout spans: 0 .. n + 3 blocks - 1.
  int Count() const { return agents_ + 3 * blocks_; }
  /// The first participant of the same process as participant `id` (an agent is its own).
  int HomeOf(int id) const;
  /// Who participant `id` is, in words: "the source", "agent 7", "the monitor (agents 51-100)".
  std::string WhoIs(int id) const;

  /// Whom agent `agent` exchanges samples with: its in-neighbours (it reads their states), its
  /// listeners (they read its state), its block's participants of the source (control, Zs) and of
  /// both monitors (records, reports, heartbeats). Ascending, without duplicates.
  std::vector<int> AgentPeers(const Graph& graph, int agent) const;
  /// Whom a hub's participant `self` announces itself to: the other hubs' participants of its
  /// block, not the agents. They talk to every agent of the block, but every agent announces itself
  /// to them, and a hub answers each new participant by sending its announcement again to everyone
  /// it knows (Fast DDS 2.9's PDPSimple::assignRemoteEndpoints): with every agent among its initial
  /// peers too, a hub's start-up sent about 2 n^2 announcements (some 320 000 at grid:20x20).
  std::vector<int> HubPeers(int self) const;

 private:
  /// The block of hub participant `id`.
  int HubBlockOf(int id) const { return id <= agents_ + 2 ? 0 : (id - agents_) / 3; }

  int agents_;
  int per_hub_;
  int blocks_;
};

}  // namespace dsr::protocol
