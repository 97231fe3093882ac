// dsr-pingpong: the latency floor of one DDS hop on this machine, with the agents' own transport
// and QoS. `--role pong` echoes; `--role ping` sends, times each round trip, prints percentiles.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <vector>

#include "dsr/cli/options.hpp"
#include "dsr/cli/program_options.hpp"
#include "dsr/dds/endpoints.hpp"
#include "dsr/dds/version.hpp"
#include "dsr/node/clock.hpp"
#include "dsr/node/scheduling.hpp"
#include "dsr/node/watchdog.hpp"
#include "dsr_messagesPubSubTypes.h"
#include "dsr/dds/qos.hpp"

namespace {

using State = dsr_msgs::AgentStatePubSubType;
using Clock = std::chrono::steady_clock;

int Run(int argc, char** argv) {
  dsr::cli::CommandLine cli("dsr-pingpong", "round-trip latency of one DDS hop");
  cli.set_version(dsr::dds::VersionWithFastDds());
  const dsr::cli::PingPongOptionTable& table = dsr::cli::PingPongOptionRows();
  table.Declare(cli);
  if (!cli.Parse(argc, argv)) return 0;
  const dsr::cli::PingPongOptions own = table.From(cli);
  const auto options = dsr::node::NodeOptionsFrom(cli, 2);
  dsr::node::ApplyScheduling(options.batch_scheduling);  // as the processes it is the floor of
  const bool ping = own.role == dsr::cli::PingRole::kPing;
  const int count = own.count;
  dsr::node::InstallStopHandlers();

  dsr::dds::Participant participant(options.dds, ping ? "dsr-ping" : "dsr-pong");
  dsr::dds::Writer<State> writer(participant, ping ? "ping" : "pong", dsr::dds::StreamWriterQos(options.stream));
  std::atomic<long long> last_seen{-1};
  std::vector<double> rtt_us;
  rtt_us.reserve(static_cast<size_t>(count));
  Clock::time_point sent_at;
  dsr_msgs::AgentState out;
  auto send = [&](long long k) {
    out.step(k);
    sent_at = Clock::now();
    writer.Write(out);
  };
  dsr::dds::Reader<State> reader(
      participant, ping ? "pong" : "ping", dsr::dds::StreamReaderQos(options.stream),
      [&](const dsr_msgs::AgentState& s) {
        if (!ping) {  // echo
          out.step(s.step());
          writer.Write(out);
          last_seen.store(s.step());
          return;
        }
        if (s.step() != last_seen.load() + 1) return;  // a late duplicate
        rtt_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - sent_at).count());
        last_seen.store(s.step());
        if (s.step() + 1 < count) send(s.step() + 1);
        participant.signal().Notify();
      });
  participant.Enable();
  auto& signal = participant.signal();
  if (!signal.WaitUntil([&] { return writer.matched() >= 1 && reader.matched() >= 1; }, options.ready_timeout)) {
    std::cerr << "dsr-pingpong: no peer matched" << std::endl;
    return 3;
  }
  if (!ping) {  // until the pinger is gone
    signal.WaitUntil([&] { return dsr::node::StopRequested() || (last_seen.load() >= 0 && reader.matched() == 0); },
                     std::chrono::seconds(120));
    return 0;
  }
  // Warm-up, and a resend if a best-effort sample is ever lost.
  send(0);
  while (last_seen.load() + 1 < count) {
    const long long before = last_seen.load();
    if (!signal.WaitUntil([&] { return last_seen.load() != before; }, std::chrono::milliseconds(200))) send(before + 1);
  }
  std::sort(rtt_us.begin(), rtt_us.end());
  auto pct = [&](double p) { return rtt_us[static_cast<size_t>(p * static_cast<double>(rtt_us.size() - 1))]; };
  std::printf("round_trip_us p50 %.1f p90 %.1f p99 %.1f over %zu\n", pct(0.5), pct(0.9), pct(0.99), rtt_us.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return dsr::cli::RunMain("dsr-pingpong", [&] { return Run(argc, argv); });
}
