// The --graph generators and their specs (docs/graphs.md): every network here has weight-1 links
// and the source link, weight 1, on the last agent.
#include <cmath>
#include <fstream>
#include <queue>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "dsr/core/graph.hpp"
#include "dsr/core/number_format.hpp"

namespace dsr {

std::uint64_t SplitMix64::Next() {
  std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

namespace {

constexpr int kMaxAgents = 100000;  // as the graph file format allows
using Neighbours = std::vector<std::vector<int>>;

// The shortest decimal text that reads back as `value`, for names that repeat the run.
std::string ShortestExact(double value) {
  for (int digits = 1; digits <= 17; ++digits) {
    std::ostringstream out;
    out.precision(digits);
    out << value;
    if (std::stod(out.str()) == value) return out.str();
  }
  return FormatExact(value);
}

void RequireAgents(const std::string& name, long long n, long long low, long long high) {
  if (n < low || n > high)
    throw std::invalid_argument(name + ": need " + std::to_string(low) + ".." +
                                std::to_string(high) + " agents");
}

// Agents laid out evenly on a circle whose neighbouring points are 1 apart (radius 1 for fewer
// than 3), its centre at (radius, radius) so every coordinate is >= 0 as on the grid.
void OnCircle(int count, std::vector<double>& x, std::vector<double>& y) {
  const double pi = std::acos(-1.0);
  const double radius = count < 3 ? 1.0 : 0.5 / std::sin(pi / count);
  for (int i = 0; i < count; ++i) {
    const double angle = 2.0 * pi * i / count;
    x.push_back(radius + radius * std::cos(angle));
    y.push_back(radius + radius * std::sin(angle));
  }
}

void Link(Neighbours& in, int a, int b) {
  in[static_cast<size_t>(a - 1)].push_back(b);
  in[static_cast<size_t>(b - 1)].push_back(a);
}

struct Points {
  std::vector<double> x, y;
};

Points UniformPoints(int n, std::uint64_t seed) {
  SplitMix64 random(seed);
  Points p;
  for (int i = 0; i < n; ++i) {
    p.x.push_back(random.Uniform());
    p.y.push_back(random.Uniform());
  }
  return p;
}

// The agents no path of links joins to agent n, ascending (empty when connected).
std::vector<int> UnconnectedToLast(const Neighbours& in) {
  const size_t n = in.size();
  std::vector<bool> reached(n, false);
  std::queue<int> frontier;
  reached[n - 1] = true;
  frontier.push(static_cast<int>(n));
  while (!frontier.empty()) {
    const int id = frontier.front();
    frontier.pop();
    for (int next : in[static_cast<size_t>(id - 1)])
      if (!reached[static_cast<size_t>(next - 1)]) {
        reached[static_cast<size_t>(next - 1)] = true;
        frontier.push(next);
      }
  }
  std::vector<int> missing;
  for (size_t i = 0; i < n; ++i)
    if (!reached[i]) missing.push_back(static_cast<int>(i + 1));
  return missing;
}

std::string IdList(const std::vector<int>& ids) {
  std::string text;
  for (size_t i = 0; i < ids.size() && i < 20; ++i) text += (i == 0 ? "" : " ") + std::to_string(ids[i]);
  return text + (ids.size() > 20 ? " ..." : "");
}

// Directed: in[i - 1] holds j when agent i listens to j. `listeners` is its transpose.
class Digraph {
 public:
  explicit Digraph(int n) : in_(static_cast<size_t>(n)), listeners_(static_cast<size_t>(n)),
                            reached_(static_cast<size_t>(n), false) {}
  void Add(int to, int from) {
    in_[static_cast<size_t>(to - 1)].push_back(from);
    listeners_[static_cast<size_t>(from - 1)].push_back(to);
  }
  // Marks `id` and every agent a path of edges from it reaches.
  void Reach(int id) {
    if (reached(id)) return;
    std::queue<int> frontier;
    reached_[static_cast<size_t>(id - 1)] = true;
    frontier.push(id);
    while (!frontier.empty()) {
      const int at = frontier.front();
      frontier.pop();
      for (int next : listeners_[static_cast<size_t>(at - 1)])
        if (!reached(next)) {
          reached_[static_cast<size_t>(next - 1)] = true;
          frontier.push(next);
        }
    }
  }
  bool reached(int id) const { return reached_[static_cast<size_t>(id - 1)]; }
  int size() const { return static_cast<int>(in_.size()); }
  const Neighbours& in() const { return in_; }

 private:
  Neighbours in_, listeners_;
  std::vector<bool> reached_;
};

}  // namespace

Graph Graph::Torus(int rows, int cols) {
  const std::string name = "torus:" + std::to_string(rows) + "x" + std::to_string(cols);
  if (rows < 3 || cols < 3) throw std::invalid_argument(name + ": need at least 3 rows and 3 columns");
  RequireAgents(name, static_cast<long long>(rows) * cols, 9, kMaxAgents);
  Neighbours in(static_cast<size_t>(rows * cols));
  auto id = [&](int row, int col) { return ((row + rows) % rows) * cols + (col + cols) % cols + 1; };
  for (int row = 0; row < rows; ++row)
    for (int col = 0; col < cols; ++col) {
      Link(in, id(row, col), id(row, col + 1));  // R, C >= 3: no pair is linked twice
      Link(in, id(row, col), id(row + 1, col));
    }
  Graph g = FromNeighbours(name, in);
  g.layout_cols_ = cols;
  return g;
}

Graph Graph::Ring(int n) {
  const std::string name = "ring:" + std::to_string(n);
  RequireAgents(name, n, 3, kMaxAgents);
  Neighbours in(static_cast<size_t>(n));
  for (int i = 1; i <= n; ++i) Link(in, i, i % n + 1);
  Graph g = FromNeighbours(name, in);
  OnCircle(n, g.x_, g.y_);
  return g;
}

Graph Graph::Line(int n) {
  const std::string name = "line:" + std::to_string(n);
  RequireAgents(name, n, 2, kMaxAgents);
  Neighbours in(static_cast<size_t>(n));
  for (int i = 1; i < n; ++i) Link(in, i, i + 1);
  Graph g = FromNeighbours(name, in);
  g.layout_cols_ = n;  // one row
  return g;
}

Graph Graph::Complete(int n) {
  const std::string name = "complete:" + std::to_string(n);
  RequireAgents(name, n, 2, kMaxDenseAgents);
  Neighbours in(static_cast<size_t>(n));
  for (int i = 1; i <= n; ++i)
    for (int j = i + 1; j <= n; ++j) Link(in, i, j);
  Graph g = FromNeighbours(name, in);
  OnCircle(n, g.x_, g.y_);
  return g;
}

Graph Graph::Star(int n) {
  const std::string name = "star:" + std::to_string(n);
  RequireAgents(name, n, 2, kMaxAgents);
  Neighbours in(static_cast<size_t>(n));
  for (int i = 1; i < n; ++i) Link(in, i, n);
  Graph g = FromNeighbours(name, in);
  OnCircle(n - 1, g.x_, g.y_);
  const double centre = n - 1 < 3 ? 1.0 : 0.5 / std::sin(std::acos(-1.0) / (n - 1));
  g.x_.push_back(centre);
  g.y_.push_back(centre);
  return g;
}

Graph Graph::Geometric(int n, double radius, std::uint64_t seed) {
  const std::string name =
      "geometric:" + std::to_string(n) + ":" + ShortestExact(radius) + ":" + std::to_string(seed);
  RequireAgents(name, n, 2, kMaxDenseAgents);
  if (!(radius > 0.0 && radius <= std::sqrt(2.0)))
    throw std::invalid_argument(name + ": the radius must be in (0, sqrt 2]");
  const Points p = UniformPoints(n, seed);
  Neighbours in(static_cast<size_t>(n));
  const double reach = radius * radius;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double dx = p.x[static_cast<size_t>(i)] - p.x[static_cast<size_t>(j)];
      const double dy = p.y[static_cast<size_t>(i)] - p.y[static_cast<size_t>(j)];
      if (dx * dx + dy * dy < reach) Link(in, i + 1, j + 1);
    }
  const std::vector<int> apart = UnconnectedToLast(in);
  if (!apart.empty())
    throw std::invalid_argument(
        name + ": not connected: no chain of links within the radius joins agent" +
        (apart.size() > 1 ? "s " : " ") + IdList(apart) + " to agent " + std::to_string(n) +
        ", the pinned one (use a larger R or another SEED)");
  Graph g = FromNeighbours(name, in);
  const double scale = std::sqrt(static_cast<double>(n));  // about 1 between neighbours, as the grid
  for (int i = 0; i < n; ++i) {
    g.x_.push_back(scale * p.x[static_cast<size_t>(i)]);
    g.y_.push_back(scale * p.y[static_cast<size_t>(i)]);
  }
  return g;
}

Graph Graph::RandomDigraph(int n, double p, std::uint64_t seed) {
  const std::string name =
      "digraph:" + std::to_string(n) + ":" + ShortestExact(p) + ":" + std::to_string(seed);
  RequireAgents(name, n, 2, kMaxDenseAgents);
  if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument(name + ": the probability must be in [0, 1]");
  SplitMix64 random(seed);
  Digraph d(n);
  for (int i = 1; i <= n; ++i)
    for (int j = 1; j <= n; ++j)
      if (i != j && random.Uniform() < p) d.Add(i, j);
  d.Reach(n);  // the pinned agent
  for (int u = 1; u <= n; ++u) {
    if (d.reached(u)) continue;
    for (int distance = 1;; ++distance) {  // agent n is reached, so this ends
      const int lower = u - distance, upper = u + distance;
      const int from = lower >= 1 && d.reached(lower) ? lower
                       : upper <= n && d.reached(upper) ? upper
                                                        : 0;
      if (from == 0) continue;
      d.Add(u, from);
      d.Reach(u);
      break;
    }
  }
  return FromNeighbours(name, d.in());
}

namespace {

struct Kind {
  const char* name;
  const char* form;  // what follows "expected "
};

const std::vector<Kind>& Kinds() {
  static const std::vector<Kind> kinds{
      {"grid", "grid:RxC, e.g. grid:5x5"},
      {"torus", "torus:RxC with R, C >= 3 and R * C <= 100000, e.g. torus:5x5"},
      {"ring", "ring:N with N in 3..100000, e.g. ring:8"},
      {"line", "line:N with N in 2..100000, e.g. line:10"},
      {"complete", "complete:N with N in 2..2000, e.g. complete:10"},
      {"star", "star:N with N in 2..100000, e.g. star:10"},
      {"geometric",
       "geometric:N:R:SEED with N in 2..2000, R in (0, sqrt 2] and SEED in 0..2^64-1, "
       "e.g. geometric:30:0.35:1"},
      {"digraph",
       "digraph:N:P:SEED with N in 2..2000, P in [0, 1] and SEED in 0..2^64-1, e.g. digraph:10:0.2:1"},
  };
  return kinds;
}

std::vector<std::string> SplitColons(const std::string& text) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, ':')) parts.push_back(part);
  if (!text.empty() && text.back() == ':') parts.push_back("");
  return parts;
}

bool AllDigits(const std::string& text, size_t max_length) {
  return !text.empty() && text.size() <= max_length &&
         text.find_first_not_of("0123456789") == std::string::npos;
}

// The parameters of a spec; each reader returns false when its token is not of the form.
struct SpecReader {
  std::vector<std::string> parts;  // after the kind

  bool Count(size_t index, long long low, long long high, int& value) const {
    if (!AllDigits(parts[index], 7)) return false;
    const long long n = std::stoll(parts[index]);
    value = static_cast<int>(n);
    return n >= low && n <= high;
  }
  bool Real(size_t index, double& value) const {
    try {
      value = ParseDouble(parts[index], "--graph");
      return true;
    } catch (const std::invalid_argument&) {
      return false;
    }
  }
  bool Seed(size_t index, std::uint64_t& value) const {
    if (!AllDigits(parts[index], 20)) return false;
    try {
      value = std::stoull(parts[index]);
      return true;
    } catch (const std::out_of_range&) {
      return false;
    }
  }
};

Graph BuildFromSpec(const Kind& kind, const std::vector<std::string>& parts) {
  const std::string k = kind.name;
  const SpecReader read{std::vector<std::string>(parts.begin() + 1, parts.end())};
  const size_t count = read.parts.size();
  int n = 0;
  if (k == "grid" || k == "torus") {
    static const std::regex shape(R"((\d{1,6})x(\d{1,6}))");
    std::smatch m;
    if (count == 1 && std::regex_match(read.parts[0], m, shape)) {
      const int rows = std::stoi(m[1]), cols = std::stoi(m[2]);
      if (k == "grid") return Graph::Grid(rows, cols);
      if (rows >= 3 && cols >= 3 && static_cast<long long>(rows) * cols <= kMaxAgents)
        return Graph::Torus(rows, cols);
    }
  } else if (k == "ring" || k == "line" || k == "star" || k == "complete") {
    const int low = k == "ring" ? 3 : 2;
    const int high = k == "complete" ? Graph::kMaxDenseAgents : kMaxAgents;
    if (count == 1 && read.Count(0, low, high, n))
      return k == "ring" ? Graph::Ring(n) : k == "line" ? Graph::Line(n)
             : k == "star" ? Graph::Star(n) : Graph::Complete(n);
  } else {  // geometric, digraph
    double x = 0.0;
    std::uint64_t seed = 0;
    if (count == 3 && read.Count(0, 2, Graph::kMaxDenseAgents, n) && read.Real(1, x) &&
        read.Seed(2, seed)) {
      if (k == "geometric" && x > 0.0 && x <= std::sqrt(2.0)) return Graph::Geometric(n, x, seed);
      if (k == "digraph" && x >= 0.0 && x <= 1.0) return Graph::RandomDigraph(n, x, seed);
    }
  }
  throw std::invalid_argument(std::string("expected ") + kind.form);
}

}  // namespace

Graph Graph::Load(const std::string& spec) {
  const std::vector<std::string> parts = SplitColons(spec);
  for (const Kind& kind : Kinds()) {
    if (parts.size() < 2 || parts[0] != kind.name) continue;
    try {
      return BuildFromSpec(kind, parts);
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      // The builders name their canonical spec; the form message names the one given.
      throw std::invalid_argument("--graph " + Printable(what.rfind("expected ", 0) == 0
                                                             ? spec + ": " + what
                                                             : what));
    }
  }
  static const std::regex kind_like(R"([a-z]+:.*)");
  if (std::regex_match(spec, kind_like) && !std::ifstream(spec)) {
    std::string kinds;
    for (const Kind& kind : Kinds()) kinds += (kinds.empty() ? "" : ", ") + std::string(kind.name);
    throw std::invalid_argument("--graph " + Printable(spec) + ": no such graph file, and '" +
                                spec.substr(0, spec.find(':')) + "' is not a generator (" + kinds +
                                "; see docs/graphs.md)");
  }
  return LoadFile(spec);
}

}  // namespace dsr
