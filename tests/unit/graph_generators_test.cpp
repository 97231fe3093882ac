// The --graph generators against independent implementations of their definitions
// (docs/graphs.md), their specs' errors, and the graph file Graph::ToText writes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "dsr/core/graph.hpp"
#include "expect_text.hpp"

namespace dsr::test {
namespace {

// In-link counts of two seeded specs, computed once with this code: a change of the generator or
// of its random draws shows here even if the reference implementations below changed with it.
constexpr size_t kGeometric30Edges = 276;  // geometric:30:0.35:1, 138 links
constexpr size_t kDigraph10Edges = 21;     // digraph:10:0.2:1

using Edges = std::set<std::pair<int, int>>;  // (i, j): agent i listens to agent j

Edges EdgesOf(const Graph& g) {
  Edges edges;
  for (const AgentRow& r : g.rows())
    for (const InLink& link : r.in) edges.emplace(r.id, link.from);
  return edges;
}

// Every pair (i, j), i != j, for which `linked` holds.
Edges EdgesWhere(int n, const std::function<bool(int, int)>& linked) {
  Edges edges;
  for (int i = 1; i <= n; ++i)
    for (int j = 1; j <= n; ++j)
      if (i != j && linked(i, j)) edges.emplace(i, j);
  return edges;
}

// Assumption 1 by a fixed point: an agent is reached when it listens to one that is.
bool SourceReachesEveryAgent(const Graph& g) {
  std::vector<bool> reached(static_cast<size_t>(g.size()));
  for (const AgentRow& r : g.rows()) reached[static_cast<size_t>(r.id - 1)] = r.source_weight > 0.0;
  for (bool changed = true; changed;) {
    changed = false;
    for (const AgentRow& r : g.rows())
      for (const InLink& link : r.in)
        if (!reached[static_cast<size_t>(r.id - 1)] && reached[static_cast<size_t>(link.from - 1)])
          reached[static_cast<size_t>(r.id - 1)] = changed = true;
  }
  for (bool r : reached)
    if (!r) return false;
  return true;
}

// What every generator promises beside its edges: in-links ascending with weight 1, the source
// with weight 1 on the last agent alone, zero initial states, Assumption 1.
void ExpectGeneratorContract(const Graph& g) {
  for (const AgentRow& r : g.rows()) {
    for (size_t k = 0; k < r.in.size(); ++k) {
      EXPECT_EQ(r.in[k].weight, 1.0) << g.name() << " agent " << r.id;
      if (k > 0) {
        EXPECT_LT(r.in[k - 1].from, r.in[k].from) << g.name() << " agent " << r.id;
      }
    }
    EXPECT_EQ(r.source_weight, r.id == g.size() ? 1.0 : 0.0) << g.name() << " agent " << r.id;
  }
  EXPECT_EQ(g.initial(), std::vector<double>(static_cast<size_t>(g.size()), 0.0));
  EXPECT_TRUE(SourceReachesEveryAgent(g)) << g.name();
}

TEST(RingGraph, EachAgentListensToItsTwoNeighboursOnTheCycle) {
  for (int n : {3, 4, 8, 25}) {
    const Graph g = Graph::Load("ring:" + std::to_string(n));
    EXPECT_EQ(g.name(), "ring:" + std::to_string(n));
    ASSERT_EQ(g.size(), n);
    EXPECT_EQ(EdgesOf(g), EdgesWhere(n, [n](int i, int j) {
                const int gap = (i - j + n) % n;
                return gap == 1 || gap == n - 1;
              }));
    ExpectGeneratorContract(g);
    // On a circle, neighbours one apart.
    for (int i = 1; i <= n; ++i) {
      const int next = i % n + 1;
      EXPECT_NEAR(std::hypot(g.PositionX(i) - g.PositionX(next), g.PositionY(i) - g.PositionY(next)),
                  1.0, 1e-12);
    }
  }
}

TEST(LineGraph, AChain) {
  for (int n : {2, 3, 10}) {
    const Graph g = Graph::Load("line:" + std::to_string(n));
    ASSERT_EQ(g.size(), n);
    EXPECT_EQ(EdgesOf(g), EdgesWhere(n, [](int i, int j) { return std::abs(i - j) == 1; }));
    ExpectGeneratorContract(g);
    EXPECT_EQ(g.PositionX(n), n - 1);
    EXPECT_EQ(g.PositionY(n), 0.0);
  }
}

TEST(TorusGraph, TheGridWithWrapAroundLinks) {
  for (const auto& [rows, cols] : std::vector<std::pair<int, int>>{{3, 3}, {3, 5}, {4, 6}}) {
    const std::string spec = "torus:" + std::to_string(rows) + "x" + std::to_string(cols);
    const Graph g = Graph::Load(spec);
    EXPECT_EQ(g.name(), spec);
    ASSERT_EQ(g.size(), rows * cols);
    EXPECT_EQ(EdgesOf(g), EdgesWhere(rows * cols, [&, rows = rows, cols = cols](int i, int j) {
                const int dr = ((i - 1) / cols - (j - 1) / cols + rows) % rows;
                const int dc = ((i - 1) % cols - (j - 1) % cols + cols) % cols;
                const bool row_step = dr == 1 || dr == rows - 1, col_step = dc == 1 || dc == cols - 1;
                return (row_step && dc == 0) || (col_step && dr == 0);
              }));
    ExpectGeneratorContract(g);
    for (int id = 1; id <= g.size(); ++id) {
      EXPECT_EQ(g.row(id).in.size(), 4u) << spec << " agent " << id;
      EXPECT_EQ(g.PositionX(id), (id - 1) % cols);  // numbered and drawn as grid:RxC
      EXPECT_EQ(g.PositionY(id), (id - 1) / cols);
    }
  }
}

TEST(CompleteGraph, EveryPair) {
  for (int n : {2, 5, 12}) {
    const Graph g = Graph::Load("complete:" + std::to_string(n));
    EXPECT_EQ(EdgesOf(g), EdgesWhere(n, [](int, int) { return true; }));
    ExpectGeneratorContract(g);
  }
}

TEST(StarGraph, TheLastAgentIsThePinnedHub) {
  for (int n : {2, 3, 9}) {
    const Graph g = Graph::Load("star:" + std::to_string(n));
    EXPECT_EQ(EdgesOf(g), EdgesWhere(n, [n](int i, int j) { return i == n || j == n; }));
    ExpectGeneratorContract(g);
  }
}

// SplitMix64 written again from its definition (Steele, Lea, Flood 2014; Vigna's splitmix64.c).
struct ReferenceSplitMix {
  std::uint64_t x;
  std::uint64_t Next() {
    std::uint64_t z = x += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double Uniform() { return std::ldexp(static_cast<double>(Next() >> 11), -53); }
};

TEST(SplitMix64, KnownOutputsAndUniformDraws) {
  SplitMix64 random(0);
  EXPECT_EQ(random.Next(), 0xe220a8397b1dcdafull);  // the published first outputs for seed 0
  EXPECT_EQ(random.Next(), 0x6e789e6aa1b965f4ull);
  SplitMix64 ours(12345);
  ReferenceSplitMix theirs{12345};
  for (int i = 0; i < 1000; ++i) {
    const double u = ours.Uniform();
    EXPECT_EQ(u, theirs.Uniform());
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
}

Edges ReferenceGeometric(int n, double radius, std::uint64_t seed, std::vector<double>& x,
                         std::vector<double>& y) {
  ReferenceSplitMix random{seed};
  x.clear();
  y.clear();
  for (int i = 0; i < n; ++i) {
    x.push_back(random.Uniform());
    y.push_back(random.Uniform());
  }
  return EdgesWhere(n, [&](int i, int j) {
    const double dx = x[static_cast<size_t>(i - 1)] - x[static_cast<size_t>(j - 1)];
    const double dy = y[static_cast<size_t>(i - 1)] - y[static_cast<size_t>(j - 1)];
    return dx * dx + dy * dy < radius * radius;
  });
}

TEST(GeometricGraph, PointsInTheUnitSquareLinkedWithinTheRadius) {
  struct Case {
    int n;
    double radius;
    std::uint64_t seed;
  };
  for (const Case& c : {Case{30, 0.35, 1}, Case{50, 0.35, 7}, Case{9, 1.2, 18446744073709551615ull},
                        Case{20, std::sqrt(2.0), 3}}) {
    const Graph g = Graph::Geometric(c.n, c.radius, c.seed);
    std::vector<double> x, y;
    EXPECT_EQ(EdgesOf(g), ReferenceGeometric(c.n, c.radius, c.seed, x, y)) << g.name();
    ExpectGeneratorContract(g);
    const double scale = std::sqrt(static_cast<double>(c.n));
    for (int i = 1; i <= c.n; ++i) {
      EXPECT_EQ(g.PositionX(i), scale * x[static_cast<size_t>(i - 1)]);
      EXPECT_EQ(g.PositionY(i), scale * y[static_cast<size_t>(i - 1)]);
    }
  }
  // The spec names the same graph, on every platform: a regression value computed once.
  const Graph g = Graph::Load("geometric:30:0.35:1");
  EXPECT_EQ(g.name(), "geometric:30:0.35:1");
  EXPECT_EQ(EdgesOf(g), EdgesOf(Graph::Geometric(30, 0.35, 1)));
  EXPECT_EQ(EdgesOf(g).size(), kGeometric30Edges);
}

TEST(GeometricGraph, RefusedWhenNotConnected) {
  EXPECT_TRUE(Contains(InvalidArgumentMessage([] { Graph::Load("geometric:20:0.05:1"); }),
                       "--graph geometric:20:0.05:1: not connected: no chain of links within the "
                       "radius joins agents "));
}

// Assumption 1 repaired from the definition: until every agent is reached, the lowest agent
// not reached gets an edge from the reached agent nearest in id (the lower on a tie), the
// reached set recomputed from nothing each time.
Edges ReferenceDigraph(int n, double p, std::uint64_t seed) {
  ReferenceSplitMix random{seed};
  Edges edges;
  for (int i = 1; i <= n; ++i)
    for (int j = 1; j <= n; ++j)
      if (i != j && random.Uniform() < p) edges.emplace(i, j);
  for (;;) {
    std::vector<bool> reached(static_cast<size_t>(n + 1), false);
    reached[static_cast<size_t>(n)] = true;
    for (bool changed = true; changed;) {
      changed = false;
      for (const auto& [i, j] : edges)
        if (reached[static_cast<size_t>(j)] && !reached[static_cast<size_t>(i)])
          reached[static_cast<size_t>(i)] = changed = true;
    }
    int lowest = 0;
    for (int i = n; i >= 1; --i)
      if (!reached[static_cast<size_t>(i)]) lowest = i;
    if (lowest == 0) return edges;
    int nearest = 0;
    for (int r = 1; r <= n; ++r)
      if (reached[static_cast<size_t>(r)] &&
          (nearest == 0 || std::abs(r - lowest) < std::abs(nearest - lowest)))
        nearest = r;
    edges.emplace(lowest, nearest);
  }
}

TEST(RandomDigraph, SeededEdgesPlusTheRepairOfAssumptionOne) {
  struct Case {
    int n;
    double p;
    std::uint64_t seed;
  };
  for (const Case& c : {Case{10, 0.2, 1}, Case{10, 0.05, 2}, Case{40, 0.03, 3}, Case{6, 0.0, 0},
                        Case{6, 1.0, 5}, Case{25, 0.1, 99}}) {
    const Graph g = Graph::RandomDigraph(c.n, c.p, c.seed);
    EXPECT_EQ(EdgesOf(g), ReferenceDigraph(c.n, c.p, c.seed)) << g.name();
    ExpectGeneratorContract(g);
  }
  // p = 0: the repair alone, 1 <- n, then each agent from the one below it.
  EXPECT_EQ(EdgesOf(Graph::Load("digraph:4:0:9")), (Edges{{1, 4}, {2, 1}, {3, 2}}));
  EXPECT_EQ(EdgesOf(Graph::Load("digraph:10:0.2:1")).size(), kDigraph10Edges);
}

struct BadSpec {
  std::string spec;
  std::string form;  ///< after "--graph SPEC: expected "
};

TEST(GeneratorSpec, MalformedSpecsNameTheOptionAndTheForm) {
  const std::string ring = "ring:N with N in 3..100000, e.g. ring:8";
  const std::string torus = "torus:RxC with R, C >= 3 and R * C <= 100000, e.g. torus:5x5";
  const std::string geometric =
      "geometric:N:R:SEED with N in 2..2000, R in (0, sqrt 2] and SEED in 0..2^64-1, "
      "e.g. geometric:30:0.35:1";
  const std::string digraph =
      "digraph:N:P:SEED with N in 2..2000, P in [0, 1] and SEED in 0..2^64-1, e.g. digraph:10:0.2:1";
  const std::vector<BadSpec> cases{
      {"ring:2", ring}, {"ring:x", ring}, {"ring:", ring}, {"ring:3:4", ring}, {"ring:-3", ring},
      {"ring:100001", ring}, {"ring:1e3", ring},
      {"line:1", "line:N with N in 2..100000, e.g. line:10"},
      {"star:1", "star:N with N in 2..100000, e.g. star:10"},
      {"complete:2001", "complete:N with N in 2..2000, e.g. complete:10"},
      {"torus:2x5", torus}, {"torus:3", torus}, {"torus:400x400", torus}, {"torus:3x3x3", torus},
      {"geometric:10:0:1", geometric}, {"geometric:10:1.5:1", geometric},
      {"geometric:10:0.3", geometric}, {"geometric:10:0.3:-1", geometric},
      {"geometric:1:0.3:1", geometric}, {"geometric:10:nan:1", geometric},
      {"geometric:10:0.3:18446744073709551616", geometric}, {"geometric:10:0.3:1:2", geometric},
      {"digraph:10:1.5:1", digraph}, {"digraph:10:-0.1:1", digraph}, {"digraph:10:p:1", digraph},
      {"digraph:2001:0.1:1", digraph},
      {"grid:5", "grid:RxC, e.g. grid:5x5"},
  };
  for (const BadSpec& c : cases)
    EXPECT_EQ(InvalidArgumentMessage([&] { Graph::Load(c.spec); }),
              "--graph " + c.spec + ": expected " + c.form);
  EXPECT_TRUE(Contains(InvalidArgumentMessage([] { Graph::Load("grid:1x1"); }),
                       "--graph grid:1x1: need 2..100000 agents"));
  EXPECT_EQ(InvalidArgumentMessage([] { Graph::Load("hexagon:5"); }),
            "--graph hexagon:5: no such graph file, and 'hexagon' is not a generator (grid, torus, "
            "ring, line, complete, star, geometric, digraph; see docs/graphs.md)");
}

TEST(GeneratorSpec, DirectCallsCheckTheirArguments) {
  EXPECT_THROW(Graph::Ring(2), std::invalid_argument);
  EXPECT_THROW(Graph::Torus(2, 9), std::invalid_argument);
  EXPECT_THROW(Graph::Geometric(10, 0.0, 1), std::invalid_argument);
  EXPECT_THROW(Graph::Geometric(10, 1.5, 1), std::invalid_argument);
  EXPECT_THROW(Graph::RandomDigraph(10, 1.01, 1), std::invalid_argument);
  EXPECT_THROW(Graph::Complete(Graph::kMaxDenseAgents + 1), std::invalid_argument);
}

std::uint64_t Bits(double value) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

void ExpectSameNetwork(const Graph& written, const Graph& original) {
  ASSERT_EQ(written.size(), original.size()) << original.name();
  for (int id = 1; id <= original.size(); ++id) {
    const AgentRow &a = written.row(id), &b = original.row(id);
    EXPECT_EQ(Bits(a.source_weight), Bits(b.source_weight)) << original.name() << " agent " << id;
    ASSERT_EQ(a.in.size(), b.in.size()) << original.name() << " agent " << id;
    for (size_t k = 0; k < a.in.size(); ++k) {
      EXPECT_EQ(a.in[k].from, b.in[k].from) << original.name() << " agent " << id;
      EXPECT_EQ(Bits(a.in[k].weight), Bits(b.in[k].weight)) << original.name() << " agent " << id;
    }
    EXPECT_EQ(Bits(a.SelfWeight()), Bits(b.SelfWeight()));
    EXPECT_EQ(Bits(written.initial()[static_cast<size_t>(id - 1)]),
              Bits(original.initial()[static_cast<size_t>(id - 1)]));
  }
}

TEST(GraphText, ParseGivesBackEveryGeneratorBitForBit) {
  for (const char* spec : {"grid:5x5", "grid:1x7", "torus:3x3", "torus:4x5", "ring:9", "line:6",
                           "complete:7", "star:8", "geometric:30:0.35:1", "geometric:40:0.3:5",
                           "digraph:10:0.2:1", "digraph:30:0.05:4"}) {
    const Graph g = Graph::Load(spec);
    ExpectSameNetwork(Graph::Parse(g.ToText(), "written.graph"), g);
  }
}

TEST(GraphText, WeightsAndInitialStatesOfAFileSurviveExactly) {
  const Graph g = Graph::Parse(
      "agents 4\nedge 1 2 0.1\nedge 2 1 3.3333333333333335\nlink 3 4 1e-300\nedge 2 3 7\n"
      "source 4 0.30000000000000004\nsource 1 2.5\nedge 4 1\ninitial 1 -0\ninitial 2 0.1\n"
      "initial 3 -1.7976931348623157e308\n",
      "weights.graph");
  const Graph written = Graph::Parse(g.ToText(), "written.graph");
  ExpectSameNetwork(written, g);
  EXPECT_TRUE(std::signbit(written.initial()[0]));
}

}  // namespace
}  // namespace dsr::test
