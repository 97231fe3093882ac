#include "dsr/core/partition.hpp"

#include <queue>

namespace dsr {

std::vector<int> PartitionAgents(const Graph& graph, int parts) {
  const auto n = static_cast<size_t>(graph.size());
  // Undirected adjacency: placement cares about traffic, not its direction.
  std::vector<std::vector<int>> adjacent(n);
  for (const AgentRow& r : graph.rows())
    for (const InLink& link : r.in) {
      adjacent[static_cast<size_t>(r.id - 1)].push_back(link.from);
      adjacent[static_cast<size_t>(link.from - 1)].push_back(r.id);
    }
  std::vector<int> order;
  std::vector<bool> seen(n, false);
  std::queue<int> frontier;
  for (const AgentRow& r : graph.rows())
    if (r.source_weight != 0.0 && !seen[static_cast<size_t>(r.id - 1)]) {
      seen[static_cast<size_t>(r.id - 1)] = true;
      frontier.push(r.id);
    }
  while (!frontier.empty()) {
    const int id = frontier.front();
    frontier.pop();
    order.push_back(id);
    for (int next : adjacent[static_cast<size_t>(id - 1)])
      if (!seen[static_cast<size_t>(next - 1)]) {
        seen[static_cast<size_t>(next - 1)] = true;
        frontier.push(next);
      }
  }
  std::vector<int> part(n, 0);
  const int groups = parts < 1 ? 1 : parts;
  for (size_t position = 0; position < order.size(); ++position)
    part[static_cast<size_t>(order[position] - 1)] =
        static_cast<int>(position * static_cast<size_t>(groups) / order.size());
  return part;
}

}  // namespace dsr
