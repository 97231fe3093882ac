// dsr-clock-floor: the machine's real-time floor, measured beside the real-time runs. One thread
// alone, with the agents' clock (SCHED_FIFO at --rt-priority, sleeping to absolute CLOCK_REALTIME
// deadlines), wakes every --dt seconds for --periods periods and counts the wake-ups that came
// more than one period late: what no real-time network on this machine can beat.
#include <algorithm>
#include <iostream>

#include "dsr/cli/options.hpp"
#include "dsr/cli/program_options.hpp"
#include "dsr/core/number_format.hpp"
#include "dsr/dds/version.hpp"
#include "dsr/node/clock.hpp"
#include "dsr/node/scheduling.hpp"

int main(int argc, char** argv) {
  return dsr::cli::RunMain("dsr-clock-floor", [&] {
    dsr::cli::CommandLine cli("dsr-clock-floor", "late wake-ups of one real-time clock thread alone");
    cli.set_version(dsr::dds::VersionWithFastDds());
    const dsr::cli::ClockFloorOptionTable& table = dsr::cli::ClockFloorOptionRows();
    table.Declare(cli);
    if (!cli.Parse(argc, argv)) return 0;
    const double dt = cli.scenario().dt;
    const long long periods = table.periods.From(cli);
    if (!(dt > 0) || periods < 1) throw std::invalid_argument("--dt and --periods must be positive");
    const std::string warning = dsr::node::RaiseClockThreadPriority(cli.run().rt_priority);
    if (!warning.empty()) std::cerr << "dsr-clock-floor: " << warning << std::endl;
    const auto dt_ns = static_cast<std::int64_t>(dt * 1e9);
    const std::int64_t start = dsr::node::WallNs() + 10000000;
    long long late = 0;
    std::int64_t worst = 0;
    for (long long k = 0; k < periods; ++k) {
      const std::int64_t due = start + k * dt_ns;
      dsr::node::SleepUntilWallNs(due);
      const std::int64_t behind = dsr::node::WallNs() - due;
      if (behind > dt_ns) ++late;  // the agents' definition of a late update
      worst = std::max(worst, behind);
    }
    std::cout << "clock floor: " << late << " of " << periods << " wake-ups late ("
              << dsr::FormatShort(100.0 * static_cast<double>(late) / static_cast<double>(periods))
              << "%), worst " << dsr::FormatShort(static_cast<double>(worst) / 1e3) << " us" << std::endl;
    return 0;
  });
}
