// libFuzzer target: Graph::Parse on arbitrary text. A rejection must be one line naming file and
// line; an accepted graph must keep Graph's contract and survive a write-and-parse round trip.
#include <cmath>
#include <stdexcept>
#include <string>

#include "dsr/core/graph.hpp"
#include "dsr/core/number_format.hpp"
#include "fuzz_support.hpp"

namespace {

using dsr::fuzz::Require;

void RequireContract(const dsr::Graph& g) {
  const int n = g.size();
  Require(n >= 2 && n <= 100000, "agent count outside 2..100000");
  Require(g.initial().size() == static_cast<size_t>(n), "one initial state per agent");
  bool any_source = false;
  for (int id = 1; id <= n; ++id) {
    const dsr::AgentRow& r = g.row(id);
    Require(r.id == id, "row ids are 1..n in order");
    Require(std::isfinite(g.initial()[static_cast<size_t>(id - 1)]), "finite initial state");
    Require(r.source_weight >= 0.0 && std::isfinite(r.source_weight), "source weight >= 0");
    any_source = any_source || r.source_weight > 0.0;
    int previous = 0;
    for (const dsr::InLink& link : r.in) {
      Require(link.from > previous && link.from <= n, "in-links ascending, unique, in range");
      Require(link.from != id, "no self loop");
      Require(link.weight > 0.0 && std::isfinite(link.weight), "positive finite weight");
      previous = link.from;
    }
    Require(std::isfinite(r.SelfWeight()), "finite K_ii", std::to_string(id));
  }
  Require(any_source, "at least one source link");
}

// The graph in the file format, exact to the bit.
std::string Write(const dsr::Graph& g) {
  std::string text = "agents " + std::to_string(g.size()) + "\n";
  for (const dsr::AgentRow& r : g.rows()) {
    if (r.source_weight != 0.0)
      text += "source " + std::to_string(r.id) + " " + dsr::FormatExact(r.source_weight) + "\n";
    for (const dsr::InLink& link : r.in)
      text += "edge " + std::to_string(r.id) + " " + std::to_string(link.from) + " " +
              dsr::FormatExact(link.weight) + "\n";
    const double z0 = g.initial()[static_cast<size_t>(r.id - 1)];
    if (z0 != 0.0) text += "initial " + std::to_string(r.id) + " " + dsr::FormatExact(z0) + "\n";
  }
  return text;
}

void RequireSame(const dsr::Graph& a, const dsr::Graph& b) {
  Require(a.size() == b.size() && a.initial() == b.initial(), "round trip changed the size");
  for (int id = 1; id <= a.size(); ++id) {
    const dsr::AgentRow &x = a.row(id), &y = b.row(id);
    Require(x.source_weight == y.source_weight && x.in.size() == y.in.size(),
            "round trip changed a row", std::to_string(id));
    for (size_t k = 0; k < x.in.size(); ++k)
      Require(x.in[k].from == y.in[k].from && x.in[k].weight == y.in[k].weight,
              "round trip changed an edge", std::to_string(id));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text = dsr::fuzz::Text(data, size);
  const std::string file = "fuzz.graph";
  try {
    const dsr::Graph g = dsr::Graph::Parse(text, file);
    RequireContract(g);
    if (g.size() <= 2000) {
      RequireSame(g, dsr::Graph::Parse(Write(g), "written.graph"));
      Require(!g.ToDot().empty(), "DOT output");
    }
  } catch (const std::invalid_argument& e) {
    dsr::fuzz::RequireFileMessage(e.what(), file, text);
  }
  return 0;
}
