#pragma once
// The network: n agents numbered 1..n plus a virtual source, as in the paper's Section II.
#include <cstdint>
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

/// A validated network. Built only through the parsers and generators below, so it always
/// satisfies the contract: ids in range, no self loops, positive weights, Assumption 1.
/// The generators (core/src/graph_generators.cpp, specified in docs/graphs.md) link agents with
/// weight 1 and put the source link, weight 1, on the last agent, as the paper's grid does.
class Graph {
 public:
  int size() const { return static_cast<int>(rows_.size()); }
  const AgentRow& row(int id) const { return rows_.at(static_cast<size_t>(id - 1)); }
  const std::vector<AgentRow>& rows() const { return rows_; }
  /// Initial states Z[0] (zero unless the graph file sets them).
  const std::vector<double>& initial() const { return initial_; }
  /// The same network started from `initial` (n values) instead: a component of a vector run
  /// whose agents start at the source's velocity (the swarm turn).
  Graph WithInitialStates(std::vector<double> initial) const;
  /// Agents that listen to `id` (its out-neighbours), ascending.
  std::vector<int> Listeners(int id) const;
  /// Positions for the formation and the DOT layout: the grid for grid:RxC and torus:RxC, a
  /// circle for ring, complete and star (its hub in the centre), a row for line, the points of
  /// geometric (scaled by sqrt n), else a near-square layout.
  double PositionX(int id) const;
  double PositionY(int id) const;
  /// A short name: the generator spec ("grid:5x5", "ring:8", ...) or the file path.
  const std::string& name() const { return name_; }
  /// Graphviz DOT of the network, source as node "s", the pinned agents marked.
  std::string ToDot() const;
  /// The network in the graph file format, weights and initial states with 17 digits: Parse of
  /// this text gives back the same rows, weights and initial states bit for bit (not the layout).
  std::string ToText() const;

  static Graph Grid(int rows, int cols);
  /// grid:RxC with wrap-around links, R, C >= 3 (numbered as the grid).
  static Graph Torus(int rows, int cols);
  /// Agent i linked to i-1 and i+1, cyclic; n >= 3.
  static Graph Ring(int n);
  /// The chain 1 - 2 - ... - n; n >= 2.
  static Graph Line(int n);
  /// Every pair linked; n in 2..kMaxDenseAgents.
  static Graph Complete(int n);
  /// Agent n, the pinned hub, linked to every other agent; n >= 2.
  static Graph Star(int n);
  /// n points uniform in the unit square, drawn from SplitMix64(seed) (x then y for agent 1, then
  /// agent 2, ...; a draw is (next >> 11) * 2^-53), linked when dx^2 + dy^2 < radius^2.
  /// radius in (0, sqrt 2]; refused (std::invalid_argument) if the links do not connect them.
  static Graph Geometric(int n, double radius, std::uint64_t seed);
  /// Agent i listens to j (i != j) when the draw for (i, j) is below p, draws in the order
  /// i = 1..n, j = 1..n from SplitMix64(seed); then, for each agent the source cannot reach, in
  /// ascending id, an edge from the reachable agent nearest in id (the lower on a tie).
  static Graph RandomDigraph(int n, double p, std::uint64_t seed);
  /// Generators whose link count grows as n^2 take at most this many agents.
  static constexpr int kMaxDenseAgents = 2000;

  /// Parses the graph file format; errors are std::invalid_argument("FILE:LINE: ...").
  static Graph Parse(const std::string& text, const std::string& file_name);
  static Graph LoadFile(const std::string& path);
  /// A generator spec (grid:RxC, torus:RxC, ring:N, line:N, complete:N, star:N,
  /// geometric:N:R:SEED, digraph:N:P:SEED) or a path to a graph file. A malformed spec is one
  /// std::invalid_argument line "--graph SPEC: expected FORM ...".
  static Graph Load(const std::string& spec);

 private:
  // Weight-1 links into each agent (in_neighbours[i - 1], any order, no repeats), the source on
  // agent n, zero initial states, the near-square layout; validated.
  static Graph FromNeighbours(std::string name, const std::vector<std::vector<int>>& in_neighbours);
  void Validate() const;  // Assumption 1, named agents in the message
  std::string name_;
  std::vector<AgentRow> rows_;
  std::vector<double> initial_;
  int layout_cols_ = 1;
  std::vector<double> x_, y_;  // explicit positions, or empty for the layout_cols_ grid
};

/// The SplitMix64 generator (Steele, Lea and Flood 2014), fully specified so a seed gives the
/// same graph on every platform (std::uniform_real_distribution's output is not specified).
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next();
  /// Uniform in [0, 1): the top 53 bits of Next() times 2^-53.
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

 private:
  std::uint64_t state_;
};

}  // namespace dsr
