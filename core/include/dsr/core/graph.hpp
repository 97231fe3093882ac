#pragma once
// The network: n agents numbered 1..n plus a virtual source, as in the paper's Section II.
#include <string>
#include <vector>

namespace dsr {

/// One weighted in-link of an agent: the agent listens to agent `from` with weight a_ij.
struct InLink {
  int from = 0;
  double weight = 1.0;
};

/// What one agent knows of the network: its own row of the pinned Laplacian K and of B.
struct AgentRow {
  int id = 0;                  ///< 1-based agent id
  std::vector<InLink> in;      ///< in-neighbours, ascending id
  double source_weight = 0.0;  ///< B_i
  /// K_ii = sum_j a_ij + B_i, summed in ascending neighbour id so every user gets the same bits.
  double SelfWeight() const;
};

/// A validated network. Built only through the parsers below, so it always satisfies
/// the contract: ids in range, no self loops, positive weights, Assumption 1.
class Graph {
 public:
  int size() const { return static_cast<int>(rows_.size()); }
  const AgentRow& row(int id) const { return rows_.at(static_cast<size_t>(id - 1)); }
  const std::vector<AgentRow>& rows() const { return rows_; }
  /// Initial states Z[0] (zero unless the graph file sets them).
  const std::vector<double>& initial() const { return initial_; }
  /// Agents that listen to `id` (its out-neighbours), ascending.
  std::vector<int> Listeners(int id) const;
  /// Positions for the formation: the grid for grid:RxC, else a near-square layout.
  double PositionX(int id) const;
  double PositionY(int id) const;
  /// A short name: "grid:5x5" or the file path.
  const std::string& name() const { return name_; }
  /// Graphviz DOT of the network, source as node "s", the pinned agents marked.
  std::string ToDot() const;

  static Graph Grid(int rows, int cols);
  /// Parses the graph file format; errors are std::invalid_argument("FILE:LINE: ...").
  static Graph Parse(const std::string& text, const std::string& file_name);
  static Graph LoadFile(const std::string& path);
  /// "grid:RxC" or a path to a graph file.
  static Graph Load(const std::string& spec);

 private:
  void Validate() const;  // Assumption 1, named agents in the message
  std::string name_;
  std::vector<AgentRow> rows_;
  std::vector<double> initial_;
  int layout_cols_ = 1;
};

}  // namespace dsr
