// libFuzzer target: a beta schedule CSV (dsr-sim --beta-schedule, ParseBetaSchedule). A rejection
// must be one line naming the file and a line of it; an accepted schedule has steps >= 0 that
// increase and finite betas >= 0, and written back it parses to the same steps and bits.
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>

#include "dsr/core/adaptive_beta.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using dsr::fuzz::Require;
  const std::string text = dsr::fuzz::Text(data, size);
  const std::string file = "fuzz.csv";
  try {
    const dsr::BetaSchedule schedule = dsr::ParseBetaSchedule(text, file);
    Require(!schedule.empty(), "an accepted schedule has a row");
    for (size_t i = 0; i < schedule.size(); ++i) {
      Require(schedule[i].from_step >= 0, "steps >= 0");
      Require(i == 0 || schedule[i].from_step > schedule[i - 1].from_step, "steps increase");
      Require(std::isfinite(schedule[i].beta) && schedule[i].beta >= 0.0, "finite betas >= 0");
    }
    std::ostringstream out;
    dsr::WriteBetaScheduleCsv(schedule, out);
    const dsr::BetaSchedule back = dsr::ParseBetaSchedule(out.str(), file);
    Require(back.size() == schedule.size(), "written back, the same rows");
    for (size_t i = 0; i < back.size(); ++i)
      Require(back[i].from_step == schedule[i].from_step &&
                  std::memcmp(&back[i].beta, &schedule[i].beta, sizeof(double)) == 0,
              "written back, the same steps and bits");
  } catch (const std::invalid_argument& e) {
    dsr::fuzz::RequireFileMessage(e.what(), file, text);
  }
  return 0;
}
