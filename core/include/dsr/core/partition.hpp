#pragma once
// Which CPU each agent process should run on: neighbours together, so that most of a step's
// wake-ups stay on one core (a cross-core wake-up costs several times more on small VMs).
#include <vector>

#include "dsr/core/graph.hpp"

namespace dsr {

/// Splits the agents into `parts` groups of near-equal size along the graph's Fiedler vector
/// (neighbours land in the same group). Returns the group of each agent, indexed by id - 1.
std::vector<int> PartitionAgents(const Graph& graph, int parts);

}  // namespace dsr
