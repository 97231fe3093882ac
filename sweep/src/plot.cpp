#include "dsr/sweep/plot.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>

#include "dsr/core/number_format.hpp"

namespace dsr::sweep {

namespace {

bool SweepsGraph(const std::vector<Axis>& axes) {
  return !axes.empty() && axes[0].id() == ParameterId::kGraph;
}

std::string Family(const std::string& graph_spec) {
  const size_t colon = graph_spec.find(':');
  return colon == std::string::npos ? "file" : graph_spec.substr(0, colon);
}

// A gnuplot string literal: double quotes, with backslashes and quotes escaped.
std::string Quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string Fixed(double value, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

}  // namespace

double XOf(const std::vector<Axis>& axes, const Row& row) {
  const Axis& axis = axes.at(0);
  const size_t index = row.point.at(0);
  if (axis.id() == ParameterId::kGraph) return row.n;
  if (axis.id() == ParameterId::kBeta) return row.beta;
  if (axis.parameter->kind == Kind::kText) return static_cast<double>(index + 1);
  return axis.values.at(index).number;
}

std::string XLabel(const std::vector<Axis>& axes) {
  return SweepsGraph(axes) ? "agents n" : axes.at(0).name();
}

std::vector<Curve> Curves(const std::vector<Axis>& axes, const std::vector<Row>& rows) {
  std::vector<Curve> curves;
  std::map<std::pair<std::string, size_t>, size_t> curve_of;  // (family, second value) -> index
  std::map<std::string, size_t> family_index;
  for (const Row& row : rows) {
    const std::string family = SweepsGraph(axes) ? Family(axes[0].values.at(row.point[0]).text) : "";
    const size_t variant = axes.size() > 1 ? row.point.at(1) : 0;
    const auto [found, added] = curve_of.emplace(std::make_pair(family, variant), curves.size());
    if (added) {
      Curve c;
      c.family = family_index.emplace(family, family_index.size()).first->second;
      c.variant = variant;
      c.label = family;
      if (axes.size() > 1)
        c.label += (family.empty() ? "" : ", ") + axes[1].name() + " " + axes[1].values.at(variant).text;
      curves.push_back(c);
    }
    if (!row.ok() || !row.metrics.settled) continue;
    Curve& c = curves[found->second];
    c.x.push_back(XOf(axes, row));
    c.settling_steps.push_back(static_cast<double>(row.metrics.settling_steps));
    c.delta_star.push_back(row.metrics.delta_star);
  }
  return curves;
}

std::vector<std::optional<PowerLawFit>> GrowthFits(const std::vector<Axis>& axes,
                                                   const std::vector<Curve>& curves) {
  std::vector<std::optional<PowerLawFit>> fits;
  if (!SweepsGraph(axes)) return fits;
  for (const Curve& c : curves) fits.push_back(FitPowerLaw(c.x, c.settling_steps));
  return fits;
}

std::vector<Row> TunedBetaRows(const ScenarioOptions& base, const std::vector<Axis>& axes,
                               bool auto_steps) {
  std::vector<Row> rows;
  if (axes.empty() || axes[0].name() != "beta") return rows;
  std::vector<Axis> tuned = axes;
  tuned[0].values = {Value{"tuned", 0.0, true}};
  const size_t variants = axes.size() > 1 ? axes[1].values.size() : 1;
  for (size_t v = 0; v < variants; ++v) {
    Point point{0};
    if (axes.size() > 1) point.push_back(v);
    rows.push_back(RunPoint(base, tuned, point, auto_steps));
    rows.back().point[0] = 0;
  }
  return rows;
}

PlotFiles MakePlot(const std::vector<Axis>& axes, const std::vector<Curve>& curves,
                   const std::vector<std::optional<PowerLawFit>>& fits,
                   const std::vector<Row>& tuned, const std::string& title,
                   const std::string& data_path, const std::string& png_path) {
  PlotFiles files;
  std::ostringstream data, steps_plot, delta_plot;
  int block = 0;
  auto add = [&](std::ostringstream& plot, const std::string& clause) {
    plot << (plot.tellp() == 0 ? "plot " : ", \\\n     ") << clause;
  };
  for (size_t i = 0; i < curves.size(); ++i) {
    const Curve& c = curves[i];
    if (c.x.empty()) continue;
    data << "# " << (c.label.empty() ? "all points" : c.label) << "\n";
    for (size_t p = 0; p < c.x.size(); ++p)
      data << FormatExact(c.x[p]) << " " << FormatExact(c.settling_steps[p]) << " "
           << FormatExact(c.delta_star[p]) << "\n";
    data << "\n\n";
    std::string label = c.label.empty() ? "simulated" : c.label;
    if (i < fits.size() && fits[i])
      label += " (fit: n^" + Fixed(fits[i]->exponent, 2) + ")";
    const std::string style = " with linespoints lc " + std::to_string(c.family + 1) + " dt " +
                              std::to_string(c.variant + 1) + " pt " + std::to_string(c.variant + 4);
    const std::string source = Quoted(data_path) + " index " + std::to_string(block);
    add(steps_plot, source + " using 1:2" + style + " title " + Quoted(label));
    add(delta_plot, source + " using 1:3" + style + " notitle");  // the top panel's key serves both
    ++block;
  }
  std::ostringstream arrows;  // a dotted vertical line at each tuned beta, through both panels
  for (const Row& row : tuned) {
    if (!row.ok() || !row.metrics.settled) continue;
    arrows << "set arrow from " << FormatExact(row.beta) << ", graph 0 to " << FormatExact(row.beta)
           << ", graph 1 nohead dt 3 lc rgb \"black\"\n";
    const std::string label = "tuned beta " + FormatShort(row.beta) + ": " +
                              std::to_string(row.metrics.settling_steps) + " steps" +
                              (axes.size() > 1 ? " (" + axes[1].name() + " " +
                                                     axes[1].values.at(row.point.at(1)).text + ")"
                                               : std::string());
    data << "# " << label << "\n"
         << FormatExact(row.beta) << " " << row.metrics.settling_steps << " "
         << FormatExact(row.metrics.delta_star) << "\n\n\n";
    const std::string source = Quoted(data_path) + " index " + std::to_string(block);
    add(steps_plot, source + " using 1:2 with points pt 7 ps 2 lc rgb \"black\" title " + Quoted(label));
    add(delta_plot, source + " using 1:3 with points pt 7 ps 2 lc rgb \"black\" notitle");
    ++block;
  }
  files.data = data.str();

  std::ostringstream gp;
  gp << "set terminal pngcairo size 860,660 font \"sans,9\" noenhanced\n"
     << "set output " << Quoted(png_path) << "\n"
     << "set multiplot layout 2,1 title " << Quoted(title) << "\n"
     << "set grid\n"
     << (curves.size() > 1 ? "set key outside right top\nset rmargin at screen 0.7\n"
                           : "set key inside top center\n")
     << "set xlabel " << Quoted(XLabel(axes)) << "\n";
  if (SweepsGraph(axes)) {
    double low = 0.0, high = 0.0;
    for (const Curve& c : curves)
      for (double x : c.x) {
        low = low == 0.0 ? x : std::min(low, x);
        high = std::max(high, x);
      }
    gp << "set logscale xy\n";
    if (low > 0.0) gp << "set xrange [" << FormatShort(low / 1.2) << ":" << FormatShort(high * 1.2) << "]\n";
  }
  if (!SweepsGraph(axes) && axes[0].parameter->kind == Kind::kText) {
    gp << "set xtics (";
    for (size_t i = 0; i < axes[0].values.size(); ++i)
      gp << (i ? ", " : "") << Quoted(axes[0].values[i].text) << " " << i + 1;
    gp << ")\nset offsets 0.5, 0.5, 0, 0\n";
  }
  if (block == 0) {  // nothing settled: an empty frame that says so
    gp << "set label 1 \"no point settled\" at graph 0.5, 0.5 center\n"
       << "plot [0:1] [0:1] NaN notitle\nplot [0:1] [0:1] NaN notitle\n";
  } else {
    gp << arrows.str() << "set ylabel \"settling steps k_Ts\"\n" << steps_plot.str() << "\n"
       << "set ylabel \"Delta* [1/s]\"\n" << delta_plot.str() << "\n";
  }
  gp << "unset multiplot\n";
  files.script = gp.str();
  return files;
}

}  // namespace dsr::sweep
