// libFuzzer target: ReadCsv of a trajectory on arbitrary text. A rejection must be one line naming
// file and line; an accepted trajectory is rectangular, finite, and WriteCsv gives it back.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "dsr/core/trajectory.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using dsr::fuzz::Require;
  const std::string text = dsr::fuzz::Text(data, size);
  const std::string file = "fuzz-trajectory.csv";
  try {
    std::istringstream in(text);
    const dsr::Trajectory t = dsr::ReadCsv(in, file);
    Require(t.zs.size() == t.z.size(), "one Zs per row");
    Require(std::isfinite(t.dt), "finite dt");
    for (size_t k = 0; k < t.z.size(); ++k) {
      Require(std::isfinite(t.zs[k]), "finite Zs");
      Require(static_cast<int>(t.z[k].size()) == t.agents(), "rectangular rows");
      for (const double z : t.z[k]) Require(std::isfinite(z), "finite Z");
    }
    if (t.z.empty()) return 0;  // no row: nothing to write back
    std::ostringstream out;
    dsr::WriteCsv(t, out);
    std::istringstream again(out.str());
    const dsr::Trajectory u = dsr::ReadCsv(again, "written.csv");
    Require(u.zs == t.zs && u.z == t.z && (t.z.size() < 2 || u.dt == t.dt),
            "WriteCsv then ReadCsv changed the trajectory");
  } catch (const std::invalid_argument& e) {
    dsr::fuzz::RequireFileMessage(e.what(), file, text);
  }
  return 0;
}
