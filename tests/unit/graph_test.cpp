// The graph file format, its errors, and the grid:RxC networks.
#include <gtest/gtest.h>

#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "bad_graphs.hpp"
#include "dsr/core/graph.hpp"
#include "expect_text.hpp"
#include "temp_dir.hpp"

namespace dsr::test {
namespace {

std::vector<int> InIds(const AgentRow& row) {
  std::vector<int> ids;
  for (const InLink& link : row.in) ids.push_back(link.from);
  return ids;
}

class BadGraphTest : public ::testing::TestWithParam<BadGraphCase> {};

TEST_P(BadGraphTest, ParseThrowsNamingFileAndLine) {
  const BadGraphCase& c = GetParam();
  const std::string message =
      InvalidArgumentMessage([&] { Graph::Parse(c.text, "bad.graph"); });
  EXPECT_TRUE(Contains(message, ExpectedMessage(c, "bad.graph")));
}

INSTANTIATE_TEST_SUITE_P(Parser, BadGraphTest, ::testing::ValuesIn(BadGraphCases()),
                         BadGraphCaseName);

TEST(GraphParse, FileFeatures) {
  const Graph g = Graph::Parse(
      "# a comment line\n"
      "\n"
      "agents 4   # trailing comment\n"
      "   \t\n"
      "edge 3 4\n"           // default weight 1
      "link 1 3 2.5\n"       // both directions
      "edge 3 2 0.5\n"       // inserted after 4 and 1: must come out ascending
      "source 4 1.5\n"
      "edge 2 1 # weight 1 again\n"
      "initial 2 -0.25\n"
      "initial 4 1e-3\n",
      "features.graph");
  ASSERT_EQ(g.size(), 4);
  EXPECT_EQ(g.name(), "features.graph");
  EXPECT_EQ(InIds(g.row(1)), (std::vector<int>{3}));
  EXPECT_EQ(g.row(1).in[0].weight, 2.5);
  EXPECT_EQ(InIds(g.row(2)), (std::vector<int>{1}));
  EXPECT_EQ(g.row(2).in[0].weight, 1.0);
  EXPECT_EQ(InIds(g.row(3)), (std::vector<int>{1, 2, 4}));
  EXPECT_EQ(g.row(3).in[0].weight, 2.5);
  EXPECT_EQ(g.row(3).in[1].weight, 0.5);
  EXPECT_EQ(g.row(3).in[2].weight, 1.0);
  EXPECT_TRUE(g.row(4).in.empty());
  EXPECT_EQ(g.row(4).source_weight, 1.5);
  for (int id = 1; id <= 3; ++id) EXPECT_EQ(g.row(id).source_weight, 0.0) << "agent " << id;
  EXPECT_EQ(g.initial(), (std::vector<double>{0.0, -0.25, 0.0, 1e-3}));
  EXPECT_EQ(g.row(3).SelfWeight(), 4.0);
  EXPECT_EQ(g.row(4).SelfWeight(), 1.5);
  EXPECT_EQ(g.Listeners(1), (std::vector<int>{2, 3}));
  EXPECT_EQ(g.Listeners(4), (std::vector<int>{3}));
  EXPECT_EQ(g.Listeners(2), (std::vector<int>{3}));
}

TEST(GraphParse, SourceDefaultWeightIsOne) {
  const Graph g = Graph::Parse("agents 2\nsource 1\nedge 2 1\n", "g");
  EXPECT_EQ(g.row(1).source_weight, 1.0);
}

TEST(GraphLoad, FileAndErrors) {
  const TempDir dir;
  const std::string path = dir.Write("two.graph", "agents 2\nsource 2\nlink 1 2 3\n");
  const Graph g = Graph::Load(path);
  EXPECT_EQ(g.name(), path);
  ASSERT_EQ(g.size(), 2);
  EXPECT_EQ(g.row(1).in.at(0).weight, 3.0);
  EXPECT_TRUE(Contains(InvalidArgumentMessage([&] { Graph::Load(dir.File("missing.graph")); }),
                       dir.File("missing.graph") + ": cannot open graph file"));
  EXPECT_TRUE(Contains(InvalidArgumentMessage([] { Graph::Load("grid:5"); }),
                       "--graph grid:5: expected grid:RxC"));
  EXPECT_TRUE(Contains(InvalidArgumentMessage([] { Graph::Load("grid:1x1"); }),
                       "grid:1x1: need 2..100000 agents"));
}

TEST(GraphLoad, SpecWithANewlineGivesOneLine) {  // found by fuzz/graph_spec_fuzz
  EXPECT_EQ(InvalidArgumentMessage([] { Graph::Load("grid:5x\n5"); }),
            "--graph grid:5x\\n5: expected grid:RxC, e.g. grid:5x5");
}

// Neighbours by brute force over coordinates, independent of the grid builder's arithmetic.
std::vector<int> GridNeighbours(int id, int rows, int cols) {
  std::vector<int> out;
  const int r = (id - 1) / cols, c = (id - 1) % cols;
  for (int other = 1; other <= rows * cols; ++other) {
    const int orow = (other - 1) / cols, ocol = (other - 1) % cols;
    if (std::abs(orow - r) + std::abs(ocol - c) == 1) out.push_back(other);
  }
  return out;
}

TEST(GridGraph, RowMajorFourNeighboursSourceOnLast) {
  const int rows = 3, cols = 4;
  const Graph g = Graph::Load("grid:3x4");
  EXPECT_EQ(g.name(), "grid:3x4");
  ASSERT_EQ(g.size(), rows * cols);
  for (int id = 1; id <= g.size(); ++id) {
    const AgentRow& r = g.row(id);
    EXPECT_EQ(r.id, id);
    EXPECT_EQ(InIds(r), GridNeighbours(id, rows, cols)) << "agent " << id;
    for (const InLink& link : r.in) EXPECT_EQ(link.weight, 1.0);
    EXPECT_EQ(r.source_weight, id == g.size() ? 1.0 : 0.0) << "agent " << id;
    EXPECT_EQ(g.PositionX(id), (id - 1) % cols);
    EXPECT_EQ(g.PositionY(id), (id - 1) / cols);
    EXPECT_EQ(g.initial()[static_cast<size_t>(id - 1)], 0.0);
  }
  // Spot checks written out by hand: a corner, an edge and an interior agent.
  EXPECT_EQ(InIds(g.row(1)), (std::vector<int>{2, 5}));
  EXPECT_EQ(InIds(g.row(8)), (std::vector<int>{4, 7, 12}));
  EXPECT_EQ(InIds(g.row(6)), (std::vector<int>{2, 5, 7, 10}));
}

TEST(GridGraph, RejectsSizesWhoseProductOverflows) {
  // 65536 * 65537 = 2^32 + 65536: in int arithmetic this wraps to 65536, inside 2..100000.
  EXPECT_THROW(Graph::Grid(65536, 65537), std::invalid_argument);
}

TEST(GraphDot, ContainsEveryEdge) {
  for (const Graph& g : {Graph::Grid(3, 3), Graph::Parse("agents 3\nsource 2 0.5\nedge 1 2 2\n"
                                                          "edge 3 1\nedge 2 3 0.25\n",
                                                          "dot.graph")}) {
    const std::string dot = g.ToDot();
    EXPECT_EQ(dot.rfind("digraph dsr {", 0), 0u);
    size_t arrows = 0;  // edge statements, the comment aside
    std::istringstream lines(dot);
    for (std::string line; std::getline(lines, line);)
      if (line.rfind("  //", 0) != 0 && line.find(" -> ") != std::string::npos) ++arrows;
    size_t expected_arrows = 0;
    for (const AgentRow& r : g.rows()) {
      for (const InLink& link : r.in) {
        EXPECT_TRUE(Contains(dot, "  " + std::to_string(link.from) + " -> " +
                                      std::to_string(r.id) + " ["));
        ++expected_arrows;
      }
      if (r.source_weight != 0.0) {
        EXPECT_TRUE(Contains(dot, "  s -> " + std::to_string(r.id) + " ["));
        ++expected_arrows;
      }
    }
    EXPECT_EQ(arrows, expected_arrows) << dot;
  }
}

}  // namespace
}  // namespace dsr::test
