// libFuzzer target: Graph::Load on --graph specs. "grid:RxC" builds a grid or is rejected in one
// line naming the spec; the other generators (docs/graphs.md) build a network of weight-1 links
// pinned on its last agent or are rejected in one "--graph SPEC: ..." line; anything else is a
// path, made harmless by a directory that does not exist.
#include <algorithm>
#include <stdexcept>
#include <string>

#include "dsr/core/graph.hpp"
#include "fuzz_support.hpp"

namespace {

using dsr::fuzz::Require;

void RequireGrid(const dsr::Graph& g) {
  const std::string& name = g.name();
  Require(name.rfind("grid:", 0) == 0, "a grid is named grid:RxC", name);
  const size_t x = name.find('x');
  const long rows = std::stol(name.substr(5, x - 5)), cols = std::stol(name.substr(x + 1));
  Require(rows * cols == g.size() && g.size() >= 2 && g.size() <= 100000, "grid size", name);
  for (const dsr::AgentRow& r : g.rows()) {
    const long row = (r.id - 1) / cols, col = (r.id - 1) % cols;
    const size_t degree = (row > 0) + (row + 1 < rows) + (col > 0) + (col + 1 < cols);
    Require(r.in.size() == degree, "grid in-degree", name);
    Require((r.source_weight != 0.0) == (r.id == g.size()), "the last agent is the leader", name);
  }
}

// A generator's network: named by its kind, weight-1 links, the source on the last agent alone.
void RequireGenerated(const dsr::Graph& g, const std::string& kind) {
  Require(g.name().rfind(kind, 0) == 0, "a generated graph is named by its spec", g.name());
  for (const dsr::AgentRow& r : g.rows()) {
    for (const dsr::InLink& link : r.in) Require(link.weight == 1.0, "generated weights are 1", g.name());
    Require(r.source_weight == (r.id == g.size() ? 1.0 : 0.0), "the last agent is the leader", g.name());
  }
}

const char* GeneratorOf(const std::string& spec) {
  for (const char* kind : {"torus:", "ring:", "line:", "complete:", "star:", "geometric:", "digraph:"})
    if (spec.rfind(kind, 0) == 0) return kind;
  return nullptr;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string spec = dsr::fuzz::Text(data, size);
  spec.erase(std::min(spec.find('\0'), spec.size()));  // as an argv string ends
  if (spec.rfind("grid:", 0) == 0) {
    try {
      RequireGrid(dsr::Graph::Load(spec));
    } catch (const std::invalid_argument& e) {
      const std::string message = e.what();
      Require(message.find('\n') == std::string::npos, "message spans lines", message);
      Require(message.rfind("grid:", 0) == 0 || message.rfind("--graph grid:", 0) == 0,
              "message does not name the spec", message);
    }
  } else if (const char* kind = GeneratorOf(spec)) {
    try {
      RequireGenerated(dsr::Graph::Load(spec), kind);
    } catch (const std::invalid_argument& e) {
      const std::string message = e.what();
      Require(message.find('\n') == std::string::npos, "message spans lines", message);
      Require(message.rfind("--graph " + std::string(kind), 0) == 0, "message does not name the spec",
              message);
    }
  } else {
    // Path resolution stops at the missing directory, whatever the spec adds ("..", NUL, ...).
    const std::string path = "/nonexistent-dsr-fuzz/" + spec;
    try {
      dsr::Graph::Load(path);
      Require(false, "a graph loaded from a missing directory", path);
    } catch (const std::invalid_argument& e) {
      const std::string message = e.what();
      Require(message.find("cannot open graph file") != std::string::npos, "unclear message",
              message);
    }
  }
  return 0;
}
