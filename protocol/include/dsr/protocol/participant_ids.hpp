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

/// Whom agent `agent` exchanges samples with: its in-neighbours (it reads their states), its
/// listeners (they read its state), the source (control, Zs) and both monitors (reports, beats).
/// Ascending, without duplicates.
std::vector<int> AgentPeers(const Graph& graph, int agent);

/// The source and the monitors talk to everyone: 0..n+2, without `self`.
std::vector<int> EveryParticipantBut(const Graph& graph, int self);

}  // namespace dsr::protocol
