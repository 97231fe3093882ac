#include "dsr/node/node_options.hpp"

#include <unistd.h>

#include <algorithm>
#include <stdexcept>

#include "dsr/cli/options.hpp"
#include "dsr/cli/run_options.hpp"
#include "dsr/dds/names.hpp"
#include "dsr/dds/participant.hpp"
#include "dsr/node/scheduling.hpp"

namespace dsr::node {

namespace {

// What --secure changes besides the participant's properties. Data sharing stays asked for:
// Fast DDS 2.9 uses it on a topic the governance leaves unprotected and the transport on one it
// protects (it refuses to share what it must sign or encrypt). The defaults below are measured
// on grid:5x5 (docs/faults-and-security.md#its-cost); given explicitly, a combination Fast DDS
// 2.9 cannot make is an error rather than ignored.
void UseSecurity(const config::RunSettings& run, const std::string& identity, NodeOptions& o) {
  o.dds.identity = identity;
  dds::SecurityFilesOf(o.dds);  // a missing file is named now, before any DDS work
  // Shared memory beside UDP delivers a protected sample on both, and each copy is decoded
  // before the duplicate is dropped: 612-687 steps/s on grid:3x3 against 1037-1050 over UDP.
  if (!run.given.transport) o.dds.transport = dds::Transport::kUdp;
  if (o.dds.discovery == dds::Discovery::kServer) {
    // Measured: with security on, the clients of a 2.9 discovery server never match an endpoint
    // (a secure discovery server came with Fast DDS 2.10).
    if (run.given.discovery)
      throw std::invalid_argument(
          "--discovery server: Fast DDS 2.9 has no secure discovery server; "
          "use --discovery graph or simple with --secure");
    // Each participant authenticates only those it exchanges samples with: grid:5x5 was ready
    // in 3-5 s, against 37-46 s with simple discovery's 351 handshakes.
    o.dds.discovery = o.dds.transport == dds::Transport::kShm ? dds::Discovery::kSimple : dds::Discovery::kGraph;
  }
  // Permissions name topics, not senders: on a shared inbox an agent allowed to write it could
  // write a state under another in-neighbour's id. Its own topic per sender prevents that.
  if (o.per_receiver)
    throw std::invalid_argument(
        "--topics per-receiver: not with --secure (on a shared inbox DDS Security "
        "cannot tell which in-neighbour wrote a state); use --topics per-sender");
}

// The start barrier's wait, unless given: a start grows with the square of the participants.
// Secure, 15 ms each squared: Fast DDS 2.9 sends each of the source's and the monitor's key
// exchanges with one agent to every participant it knows (its volatile message writer has no
// destination filter), and each decodes and acknowledges them; measured grid:5x5 ready in 3-5 s,
// grid:10x10 in 64-81 s (2-core VM, 2026-12-20). Plain, 1.5 ms: on 2 cores grid:10x10 was ready
// in 5-7 s, grid:15x15 in 20-29 s, grid:20x20 in 66-102 s (about 0.4-0.6 ms x participants^2;
// 2026-12-22, the 2-core VM, each agent started by its own exec), with room for a slower
// machine or phase.
std::chrono::milliseconds StartWait(int processes, bool secure) {
  const auto p = static_cast<long long>(processes);
  return std::chrono::milliseconds(secure ? 15 * p * p : 3 * p * p / 2);
}

// Silence that means lost: on a saturated machine a process waits its turn for longer the more
// processes share it. grid:15x15 ran with 0.8 s; at grid:20x20 an agent was silent for 0.8 s
// right after GO, and 4 s ran (2026-12-22, the 2-core VM). 10 ms a participant: 4.02 s there.
double PlainLivelinessS(int processes) { return 0.01 * processes; }

// --on-fault wait keeps the network alive beside a SIGKILLed process. A process killed inside
// one of Fast DDS's shared-memory locks (a data-sharing reader's notification, a shared-memory
// port) leaves it locked, and Fast DDS 2.9 throws "Interprocess mutex timeout" in the next
// process that takes it, a second or two later: measured, 2 of 6 resumed runs lost a second
// agent that way with data sharing, none of many over UDP. UDP on loopback has no such lock.
void WaitOverUdp(const config::RunSettings& run, NodeOptions& o) {
  const cli::RunOptionTable& table = cli::RunOptions();
  if (run.given.delivery && o.stream.data_sharing)
    throw std::invalid_argument(
        "--delivery data-sharing: not with --on-fault wait (a killed process can leave "
        "its shared-memory locks held); use --delivery transport");
  if (run.given.transport && o.dds.transport != dds::Transport::kUdp)
    throw std::invalid_argument("--transport " + table.transport.WordOf(o.dds.transport) +
                                ": not with --on-fault wait (a killed process can leave its shared-memory "
                                "locks held); use --transport udp");
  o.stream.data_sharing = false;
  o.dds.transport = dds::Transport::kUdp;
}

// --impair acts on the UDP path: shared memory and data sharing would carry the states past it,
// and DDS Security would hide from it which datagrams carry them. A shared-memory transport or
// data sharing asked for explicitly is an error; by default the process switches to UDPv4 and
// transport delivery (the participant says so). An XML profile is checked when it is loaded: it
// must have UDPv4 transports only (dds::Participant).
void ImpairOverUdp(const config::RunSettings& run, NodeOptions& o) {
  const cli::RunOptionTable& table = cli::RunOptions();
  if (!o.dds.secure_dir.empty())
    throw std::invalid_argument(
        "--impair: not with --secure (encrypted datagrams do not say which carry states)");
  if (run.given.transport && o.dds.transport != dds::Transport::kUdp)
    throw std::invalid_argument("--transport " + table.transport.WordOf(o.dds.transport) +
                                ": not with --impair (shared memory bypasses the impaired UDP path); "
                                "use --transport udp");
  if (run.given.delivery && o.stream.data_sharing)
    throw std::invalid_argument(
        "--delivery data-sharing: not with --impair (data sharing bypasses the impaired UDP path); "
        "use --delivery transport");
  o.dds.transport = dds::Transport::kUdp;
  o.stream.data_sharing = false;
}

// --placement over several hosts: the addresses of graph discovery's fixed ports. Shared memory
// and data sharing reach only the processes of one host, and Fast DDS 2.9 takes a peer whose
// shared-memory locator it cannot open for one of its own host when the hosts share a name (the
// namespaces of launch/multihost.sh): the samples go by UDP.
void SpanHosts(const config::RunSettings& run, NodeOptions& o) {
  const cli::RunOptionTable& table = cli::RunOptions();
  const std::string file = "--placement " + run.placement;
  if (o.dds.discovery != dds::Discovery::kGraph)
    throw std::invalid_argument(file + ": with --discovery graph only (its fixed ports are what a placement "
                                "addresses)");
  if (!o.dds.profile_file.empty())
    throw std::invalid_argument(file + ": not with --dds-profile (the profile names its own locators)");
  if (!o.dds.placement.SpansHosts()) return;
  if (o.dds.transport != dds::Transport::kAuto && o.dds.transport != dds::Transport::kUdp)
    throw std::invalid_argument("--transport " + table.transport.WordOf(o.dds.transport) + ": " + file +
                                " spans hosts, which only UDP reaches; use --transport udp");
  if (run.given.delivery && o.stream.data_sharing)
    throw std::invalid_argument("--delivery data-sharing: " + file +
                                " spans hosts, which data sharing does not reach; use --delivery transport");
  o.dds.transport = dds::Transport::kUdp;
  o.stream.data_sharing = false;
}

// --interop: what lets another DDS implementation discover and read the run. The discovery
// server is Fast DDS's own protocol, data sharing its own shared-memory pools, and an inbox mixes
// the states of several agents on one topic; simple discovery, transport delivery and state/I per
// agent are plain RTPS, and UDP is the transport every implementation has. Options that undo one
// of these, given explicitly, are an error rather than ignored.
void UseInterop(const config::RunSettings& run, Topics topics, NodeOptions& o) {
  if (run.given.discovery && o.dds.discovery == dds::Discovery::kServer)
    throw std::invalid_argument(
        "--discovery server: not with --interop (the discovery server is Fast DDS's own protocol); "
        "use --discovery simple");
  if (topics == Topics::kPerReceiver)
    throw std::invalid_argument(
        "--topics per-receiver: not with --interop (an agent's state would travel in its listeners' "
        "inboxes, not on a topic of its own); use --topics per-sender");
  if (run.given.delivery && o.stream.data_sharing)
    throw std::invalid_argument(
        "--delivery data-sharing: not with --interop (Fast DDS's shared-memory pools, which no "
        "other DDS reads); use --delivery transport");
  if (o.dds.transport == dds::Transport::kShm)
    throw std::invalid_argument(
        "--transport shm: not with --interop (other DDS implementations need UDP); "
        "use --transport shm+udp or udp");
  o.interop = true;
  o.dds.portable_names = true;
  o.dds.discovery = dds::Discovery::kSimple;
  o.stream.data_sharing = false;
}

// --transport auto: UDP alone. Data sharing carries the samples in shared memory whatever the
// transport, which is left with discovery and the reliable streams' acknowledgements: a
// shared-memory transport beside UDP there only cost (2026-12-22, the 2-core VM, launch/run.sh,
// alternating: grid:10x10 ready in 3.1-3.9 s over UDP against 4.2-5.3 s with shared memory beside
// it). When the samples go by the transport (--delivery transport, --interop), Fast DDS 2.9's
// shared-memory transport was the slow path: grid:5x5 lockstep, launch/run.sh, one after the
// other on 2026-12-24: --interop 1839 steps/s over UDP against 288 with shared memory beside it,
// --delivery transport 1532 against 282 (its sends kept throwing out of
// SharedMemTransport::find_port, perf). `--transport shm+udp` keeps it on request.
dds::Transport AutoTransport() { return dds::Transport::kUdp; }

// Fast DDS 2.9 gives up on a lock of its shared memory (data sharing's pools, the shared-memory
// transport's ports) after 1 s, a limit compiled into it, and throws. With many processes to a
// core a holder can wait longer than that for the CPU: grid:25x40 on 2 cores (501 processes a
// core) lost agents to "Interprocess mutex timeout" with data sharing, stalled with the
// shared-memory transport, and ran bit-identical over UDP (ready 29.9 s); grid:20x20 (201 a core)
// ran 10 of 10 with data sharing, the faster there (85 against 58 steps/s). 2026-12-24.
constexpr int kSharedMemoryMostProcessesPerCpu = 250;

// A crowded host: unless asked otherwise, the samples go by UDP and nothing waits on shared memory.
void AvoidSharedMemoryWhenCrowded(const config::RunSettings& run, int processes, NodeOptions& o) {
  if (processes <= kSharedMemoryMostProcessesPerCpu * std::max(AllowedCpuCount(), 1)) return;
  if (run.given.delivery || run.given.transport) return;
  o.stream.data_sharing = false;
  o.dds.transport = dds::Transport::kUdp;
}

// Every option of the DDS layer, each checked by its row.
dds::DdsOptions DdsOptionsFrom(const config::RunSettings& run, int processes) {
  dds::DdsOptions o;
  o.domain = run.domain;
  o.run_id = run.run_id;
  o.profile_file = run.dds_profile;
  o.transport = run.transport;
  o.participants = processes + 8;
  o.discovery = run.discovery;
  o.discovery_port = run.discovery_port;
  if (o.discovery == dds::Discovery::kGraph && o.transport == dds::Transport::kShm) {
    // Shared memory alone announces on one port every participant listens to: there is no one
    // to leave out. UDP's unicast initial peers are what names the neighbours.
    if (run.given.discovery)
      throw std::invalid_argument("--discovery graph: needs UDP (--transport shm+udp or udp); "
                                  "with --transport shm use --discovery simple");
    o.discovery = dds::Discovery::kSimple;
  }
  // A profile of the user's own replaces graph discovery: its participants find everyone anyway,
  // and a hub with several would be heard twice.
  o.agents_per_hub = run.agents_per_hub;
  if (o.discovery != dds::Discovery::kGraph || !o.profile_file.empty()) o.agents_per_hub = 0;
  const std::string placement = run.placement;
  if (!placement.empty()) {
    o.placement = dds::ReadPlacement(placement, processes - 2);
    o.placement.PlaceHubParticipants(dds::LayoutOf(o, processes - 2));
  }
  o.secure_dir = run.secure;
  o.impairment = run.impair;
  o.ros2_names = run.ros2_names;
  // The permissions made by security/make-security.sh name the topics dsr/*/...
  if (o.ros2_names && !o.secure_dir.empty())
    throw std::invalid_argument("--ros2-names: not with --secure (its permissions name the topics dsr/*/...)");
  if (o.ros2_names) dds::Ros2RunToken(o.run_id);  // a run id ROS 2 cannot name: refused now
  return o;
}

// The delivery model (--delay-steps, --delay-dist, --loss) is the lockstep's: agents step on
// the inputs the model says had arrived, from a history of their neighbours. A real-time clock
// has delays of its own, and a resumed agent (--on-fault wait) would need those histories too.
void CheckDelivery(const ScenarioOptions& scenario, const NodeOptions& o) {
  std::string given;
  if (scenario.delay_steps != 0) given = "--delay-steps";
  else if (!scenario.delay_dist.empty()) given = "--delay-dist";
  else if (scenario.loss != 0.0) given = "--loss";
  if (given.empty()) return;
  if (o.realtime)
    throw std::invalid_argument(given + ": lockstep only (a real-time network has the delays of its clocks; docs/delay.md)");
  if (o.wait_on_fault)
    throw std::invalid_argument(given + ": not with --on-fault wait (a resumed agent would need its in-neighbours' "
                                        "histories, which custody does not keep)");
}

}  // namespace

NodeOptions NodeOptionsFrom(const config::RunSettings& run, const ScenarioOptions& scenario, int processes,
                            const std::string& identity) {
  NodeOptions o;
  o.dds = DdsOptionsFrom(run, processes);
  o.stream.reliable = run.reliable;
  o.stream.data_sharing = run.delivery == Delivery::kDataSharing;
  AvoidSharedMemoryWhenCrowded(run, processes, o);
  o.wait_on_fault = run.on_fault == OnFault::kWait;
  if (o.wait_on_fault) WaitOverUdp(run, o);
  if (o.dds.impairment) ImpairOverUdp(run, o);
  if (!o.dds.placement.empty()) SpanHosts(run, o);
  const Topics topics = run.topics;
  if (run.interop) UseInterop(run, topics, o);
  // auto: one inbox per agent, the faster layout, where it fits. DDS Security cannot tell the
  // writers of a shared inbox apart; the paused run of --on-fault wait is measured per sender,
  // which also ran faster over the UDP wait mode needs (1222 against 893 steps/s).
  // --interop: every agent's state on a topic of its own, which another DDS tool can read.
  o.per_receiver = topics == Topics::kPerReceiver ||
                   (topics == Topics::kAuto && o.dds.secure_dir.empty() && !o.wait_on_fault && !o.interop);
  if (!o.dds.secure_dir.empty()) UseSecurity(run, identity, o);
  if (o.dds.transport == dds::Transport::kAuto) o.dds.transport = AutoTransport();
  o.timeout = run.timeout;
  o.stream.liveliness_s = std::chrono::duration<double>(run.liveliness).count();
  if (!run.given.liveliness)
    o.stream.liveliness_s = std::max(o.stream.liveliness_s, PlainLivelinessS(processes));
  // A sample awaited for less than a liveliness would call the run stalled before its silent
  // sender even counts as lost: grid:25x40 on 2 cores (10 s of liveliness) saw inputs 5 s late.
  if (!run.given.timeout)
    o.timeout = std::max(o.timeout, std::chrono::duration_cast<std::chrono::milliseconds>(
                                        std::chrono::duration<double>(o.stream.liveliness_s)));
  o.ready_timeout = run.ready_timeout;
  o.ready_timeout_given = run.given.ready_timeout;
  if (!o.ready_timeout_given)
    o.ready_timeout = std::max(o.ready_timeout, StartWait(processes, !o.dds.secure_dir.empty()));
  o.expect_monitor = !run.no_monitor;
  o.require_monitor = run.require_monitor;
  if (o.require_monitor && !o.expect_monitor)
    throw std::invalid_argument("--require-monitor: not possible with --no-monitor");
  o.cpu_affinity = run.cpu_affinity;
  o.batch_scheduling = run.scheduling == Scheduling::kBatch;
  o.realtime = run.mode == Mode::kRealtime;
  if (o.wait_on_fault && o.realtime)
    throw std::invalid_argument(
        "--on-fault wait: lockstep only (a real-time network does not stop its clocks)");
  // A vector run's wire carries lockstep (with any delivery model and --impair) and real time
  // (every component of the newest sample); --on-fault wait's custody and resume are of one
  // component.
  if (scenario.dim != 1 && o.wait_on_fault)
    throw std::invalid_argument("--dim " + std::to_string(scenario.dim) +
                                ": --on-fault wait (custody, --resume) runs --dim 1");
  o.wait_timeout = run.wait_timeout;
  o.rt_write_thread = run.rt_write == RtWrite::kThread;
  o.rt_priority = run.rt_priority;
  CheckDelivery(scenario, o);
  return o;
}

NodeOptions NodeOptionsFrom(const cli::CommandLine& cli, int processes, const std::string& identity) {
  return NodeOptionsFrom(cli.run(), cli.scenario(), processes, identity);
}

bool SharedCodeLayout(const config::RunSettings& run) {
  return run.code_layout == config::CodeLayout::kShared ||
         (run.code_layout == config::CodeLayout::kAuto && run.secure.empty());
}

}  // namespace dsr::node
