#include "dsr/core/graph.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <queue>
#include <set>
#include <sstream>
#include <stdexcept>

#include "dsr/core/number_format.hpp"

namespace dsr {

double AgentRow::SelfWeight() const {
  double sum = 0.0;
  for (const InLink& link : in) sum += link.weight;
  return sum + source_weight;
}

Graph Graph::WithInitialStates(std::vector<double> initial) const {
  if (initial.size() != rows_.size()) throw std::logic_error("WithInitialStates: one value per agent expected");
  Graph g = *this;
  g.initial_ = std::move(initial);
  return g;
}

std::vector<int> Graph::Listeners(int id) const {
  std::vector<int> out;
  for (const AgentRow& r : rows_)
    for (const InLink& link : r.in)
      if (link.from == id) out.push_back(r.id);
  return out;
}

double Graph::PositionX(int id) const {
  if (!x_.empty()) return x_.at(static_cast<size_t>(id - 1));
  return static_cast<double>((id - 1) % layout_cols_);
}
double Graph::PositionY(int id) const {
  if (!y_.empty()) return y_.at(static_cast<size_t>(id - 1));
  return static_cast<double>((id - 1) / layout_cols_);
}

std::string Graph::ToDot() const {
  std::ostringstream dot;
  dot << "digraph dsr {\n  // an arrow j -> i means agent i listens to j (a_ij), s is the source\n";
  // The source sits beside the first agent it feeds, so a pinned layout (neato -n) can draw it.
  int pinned = 1;
  for (const AgentRow& r : rows_)
    if (r.source_weight != 0.0) {
      pinned = r.id;
      break;
    }
  dot << "  s [label=\"source\", shape=doublecircle, style=filled, fillcolor=gold, pos=\""
      << PositionX(pinned) + 1.0 << "," << 0.0 - PositionY(pinned) - 0.5 << "!\"];\n";
  for (const AgentRow& r : rows_) {
    dot << "  " << r.id << " [label=\"" << r.id << "\"";
    if (r.source_weight != 0.0) dot << ", style=filled, fillcolor=red, fontcolor=white";
    dot << ", pos=\"" << PositionX(r.id) << "," << 0.0 - PositionY(r.id) << "!\"];\n";
  }
  for (const AgentRow& r : rows_) {
    if (r.source_weight != 0.0)
      dot << "  s -> " << r.id << " [label=\"" << FormatShort(r.source_weight) << "\"];\n";
    for (const InLink& link : r.in)
      dot << "  " << link.from << " -> " << r.id << " [label=\"" << FormatShort(link.weight)
          << "\"];\n";
  }
  dot << "}\n";
  return dot.str();
}

std::string Graph::ToText() const {
  std::ostringstream text;
  text << "# " << Printable(name_) << ": agent I listens to agent J with weight W on 'edge I J W'\n";
  text << "agents " << size() << "\n";
  for (const AgentRow& r : rows_) {
    for (const InLink& link : r.in)
      text << "edge " << r.id << " " << link.from << " " << FormatExact(link.weight) << "\n";
    if (r.source_weight != 0.0) text << "source " << r.id << " " << FormatExact(r.source_weight) << "\n";
  }
  // A zero needs no line, unless it is -0.0, whose bits differ.
  for (size_t i = 0; i < initial_.size(); ++i)
    if (initial_[i] != 0.0 || std::signbit(initial_[i]))
      text << "initial " << i + 1 << " " << FormatExact(initial_[i]) << "\n";
  return text.str();
}

Graph Graph::FromNeighbours(std::string name, const std::vector<std::vector<int>>& in_neighbours) {
  Graph g;
  g.name_ = std::move(name);
  const size_t n = in_neighbours.size();
  g.rows_.resize(n);
  g.initial_.assign(n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    AgentRow& r = g.rows_[i];
    r.id = static_cast<int>(i + 1);
    std::vector<int> from = in_neighbours[i];
    std::sort(from.begin(), from.end());
    for (int j : from) r.in.push_back({j, 1.0});
  }
  g.rows_.back().source_weight = 1.0;
  g.layout_cols_ = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  g.Validate();
  return g;
}

Graph Graph::Grid(int rows, int cols) {
  const long long agents = static_cast<long long>(rows) * cols;  // no int overflow
  if (rows < 1 || cols < 1 || agents < 2 || agents > 100000)
    throw std::invalid_argument("grid:" + std::to_string(rows) + "x" + std::to_string(cols) +
                                ": need 2..100000 agents");
  Graph g;
  g.name_ = "grid:" + std::to_string(rows) + "x" + std::to_string(cols);
  g.layout_cols_ = cols;
  const int n = rows * cols;
  g.rows_.resize(static_cast<size_t>(n));
  g.initial_.assign(static_cast<size_t>(n), 0.0);
  for (int id = 1; id <= n; ++id) {
    AgentRow& r = g.rows_[static_cast<size_t>(id - 1)];
    r.id = id;
    const int row = (id - 1) / cols, col = (id - 1) % cols;
    // ascending id: up, left, right, down
    if (row > 0) r.in.push_back({id - cols, 1.0});
    if (col > 0) r.in.push_back({id - 1, 1.0});
    if (col + 1 < cols) r.in.push_back({id + 1, 1.0});
    if (row + 1 < rows) r.in.push_back({id + cols, 1.0});
  }
  g.rows_.back().source_weight = 1.0;  // the paper's leader: the last agent
  return g;
}

namespace {

// Line 0 (an empty file) names the whole file: "FILE: what".
[[noreturn]] void Fail(const std::string& file, int line, const std::string& what) {
  throw std::invalid_argument(file + (line > 0 ? ":" + std::to_string(line) : std::string()) +
                              ": " + Printable(what));
}

int ParseId(const std::string& token, int n, const std::string& file, int line) {
  size_t used = 0;
  long value = 0;
  try {
    value = std::stol(token, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != token.size()) Fail(file, line, "bad agent id '" + token + "'");
  if (value < 1 || value > n)
    Fail(file, line, "agent " + token + " out of range 1.." + std::to_string(n));
  return static_cast<int>(value);
}

double ParseNumber(const std::string& token, const std::string& file, int line) {
  return ParseDouble(token, file + ":" + std::to_string(line));
}

double ParseWeight(const std::vector<std::string>& words, size_t index, const std::string& file,
                   int line) {
  if (words.size() <= index) return 1.0;
  const double w = ParseNumber(words[index], file, line);
  if (!(w > 0.0)) Fail(file, line, "non-positive weight " + words[index]);
  return w;
}

void ExpectWordCount(const std::vector<std::string>& words, size_t min, size_t max,
                     const std::string& usage, const std::string& file, int line) {
  if (words.size() < min || words.size() > max) Fail(file, line, "expected '" + usage + "'");
}

}  // namespace

Graph Graph::Parse(const std::string& text, const std::string& file) {
  Graph g;
  g.name_ = file;
  std::set<std::pair<int, int>> edges;  // (to, from)
  std::vector<bool> has_initial;
  std::vector<bool> has_position;
  int first_position_line = 0;
  std::vector<int> last_line;  // per agent, the last line adding to K_ii
  bool any_source = false;
  std::istringstream in(text);
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    const size_t hash = raw.find('#');
    if (hash != std::string::npos) raw.erase(hash);
    std::istringstream fields(raw);
    std::vector<std::string> words;
    for (std::string w; fields >> w;) words.push_back(w);
    if (words.empty()) continue;
    const std::string& keyword = words[0];
    const int n = g.size();
    if (keyword == "agents") {
      if (n > 0) Fail(file, line, "'agents' given twice");
      ExpectWordCount(words, 2, 2, "agents N", file, line);
      const double count = ParseNumber(words[1], file, line);
      if (count != std::floor(count) || count < 2 || count > 100000)
        Fail(file, line, "agent count must be a whole number in 2..100000, got " + words[1]);
      const auto size = static_cast<size_t>(count);
      g.rows_.resize(size);
      for (size_t i = 0; i < size; ++i) g.rows_[i].id = static_cast<int>(i + 1);
      g.initial_.assign(size, 0.0);
      has_initial.assign(size, false);
      has_position.assign(size, false);
      last_line.assign(size, 0);
      continue;
    }
    const bool known = keyword == "edge" || keyword == "link" || keyword == "source" ||
                       keyword == "initial" || keyword == "position";
    if (!known) Fail(file, line, "unknown keyword '" + keyword + "'");
    if (n == 0) Fail(file, line, "'agents N' must come first");
    if (keyword == "edge" || keyword == "link") {
      ExpectWordCount(words, 3, 4, keyword + " I J [W]", file, line);
      const int i = ParseId(words[1], n, file, line);
      const int j = ParseId(words[2], n, file, line);
      if (i == j) Fail(file, line, "self loop on agent " + words[1]);
      const double w = ParseWeight(words, 3, file, line);
      auto add = [&](int to, int from) {
        if (!edges.emplace(to, from).second)
          Fail(file, line,
               "duplicate edge: agent " + std::to_string(to) + " already listens to agent " +
                   std::to_string(from));
        g.rows_[static_cast<size_t>(to - 1)].in.push_back({from, w});
        last_line[static_cast<size_t>(to - 1)] = line;
      };
      add(i, j);
      if (keyword == "link") add(j, i);
    } else if (keyword == "source") {
      ExpectWordCount(words, 2, 3, "source I [W]", file, line);
      const int i = ParseId(words[1], n, file, line);
      AgentRow& r = g.rows_[static_cast<size_t>(i - 1)];
      if (r.source_weight != 0.0) Fail(file, line, "duplicate source link to agent " + words[1]);
      r.source_weight = ParseWeight(words, 2, file, line);
      last_line[static_cast<size_t>(i - 1)] = line;
      any_source = true;
    } else if (keyword == "position") {
      ExpectWordCount(words, 4, 4, "position I X Y", file, line);
      const int i = ParseId(words[1], n, file, line);
      if (has_position[static_cast<size_t>(i - 1)]) Fail(file, line, "duplicate position for agent " + words[1]);
      has_position[static_cast<size_t>(i - 1)] = true;
      if (first_position_line == 0) {
        first_position_line = line;
        g.x_.assign(static_cast<size_t>(n), 0.0);
        g.y_.assign(static_cast<size_t>(n), 0.0);
      }
      g.x_[static_cast<size_t>(i - 1)] = ParseNumber(words[2], file, line);
      g.y_[static_cast<size_t>(i - 1)] = ParseNumber(words[3], file, line);
    } else {  // initial
      ExpectWordCount(words, 3, 3, "initial I Z0", file, line);
      const int i = ParseId(words[1], n, file, line);
      if (has_initial[static_cast<size_t>(i - 1)])
        Fail(file, line, "duplicate initial state for agent " + words[1]);
      has_initial[static_cast<size_t>(i - 1)] = true;
      g.initial_[static_cast<size_t>(i - 1)] = ParseNumber(words[2], file, line);
    }
  }
  if (g.size() == 0) Fail(file, line, "no 'agents N' line");
  if (!any_source) Fail(file, line, "no source link: at least one 'source I' is needed");
  // Positions are all or none: a formation with some agents on the layout grid and some placed
  // by hand would mean nothing.
  for (size_t i = 0; first_position_line != 0 && i < has_position.size(); ++i)
    if (!has_position[i])
      Fail(file, first_position_line,
           "agent " + std::to_string(i + 1) + " has no position (once one 'position' is given, every agent needs one)");
  for (AgentRow& r : g.rows_) {
    std::sort(r.in.begin(), r.in.end(),
              [](const InLink& a, const InLink& b) { return a.from < b.from; });
    if (!std::isfinite(r.SelfWeight()))
      Fail(file, last_line[static_cast<size_t>(r.id - 1)],
           "the weights into agent " + std::to_string(r.id) + " add up to more than " +
               FormatShort(std::numeric_limits<double>::max()));
  }
  g.layout_cols_ = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(g.size()))));
  g.Validate();
  return g;
}

void Graph::Validate() const {
  // Assumption 1: a directed path from the source to every agent. Information flows
  // from j to i when i listens to j, so walk the listeners from the pinned agents.
  const auto n = rows_.size();
  std::vector<std::vector<int>> listeners(n);
  for (const AgentRow& r : rows_)
    for (const InLink& link : r.in) listeners[static_cast<size_t>(link.from - 1)].push_back(r.id);
  std::vector<bool> reached(n, false);
  std::queue<int> frontier;
  for (const AgentRow& r : rows_)
    if (r.source_weight != 0.0) {
      reached[static_cast<size_t>(r.id - 1)] = true;
      frontier.push(r.id);
    }
  while (!frontier.empty()) {
    const int id = frontier.front();
    frontier.pop();
    for (int next : listeners[static_cast<size_t>(id - 1)])
      if (!reached[static_cast<size_t>(next - 1)]) {
        reached[static_cast<size_t>(next - 1)] = true;
        frontier.push(next);
      }
  }
  std::string missing;
  int count = 0;
  for (size_t i = 0; i < n; ++i)
    if (!reached[i]) {
      if (count < 20) missing += (missing.empty() ? "" : " ") + std::to_string(i + 1);
      ++count;
    }
  if (count > 0)
    throw std::invalid_argument(name_ + ": no directed path from the source to agent" +
                                (count > 1 ? "s " : " ") + missing + (count > 20 ? " ..." : "") +
                                " (Assumption 1)");
}

Graph Graph::LoadFile(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::invalid_argument(path + ": cannot open graph file");
  std::ostringstream text;
  text << file.rdbuf();
  return Parse(text.str(), path);
}

}  // namespace dsr
