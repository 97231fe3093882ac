#pragma once
// Who is who on the RTPS wire: every process of a run has a fixed participant id, which fixes its
// well-known ports (7400 + 250 domain + 10 + 2 id), so a process can name the participants it
// talks to before any of them has started. Pure: no DDS.
#include <vector>

#include "dsr/core/graph.hpp"

namespace dsr::protocol {

/// The source (and the run's coordinator).
constexpr int kSourceParticipant = 0;
/// Agent I's participant id is I.
inline int AgentParticipant(int agent) { return agent; }
/// The run's monitor is n + 1; a monitor joining beside it (--join) n + 2.
inline int MonitorParticipant(const Graph& graph, bool joining) { return graph.size() + (joining ? 2 : 1); }

/// How many participant ids a run's layout spans: 0 .. n + 2.
inline int ParticipantCount(const Graph& graph) { return graph.size() + 3; }

/// Whom agent `agent` exchanges samples with: its in-neighbours (it reads their states), its
/// listeners (they read its state), the source (control, Zs) and both monitors (reports, beats).
/// Ascending, without duplicates.
std::vector<int> AgentPeers(const Graph& graph, int agent);

/// Whom the source or a monitor announces itself to: the other two of them, not the agents.
/// They talk to every agent, but every agent announces itself to them, and a hub answers each
/// new participant by sending its announcement again to everyone it knows (Fast DDS 2.9's
/// PDPSimple::assignRemoteEndpoints): with every agent among its initial peers too, a hub's
/// start-up sent about 2 n^2 announcements (some 320 000 at grid:20x20).
std::vector<int> HubPeers(const Graph& graph, int self);

}  // namespace dsr::protocol
