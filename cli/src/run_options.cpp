#include "dsr/cli/run_options.hpp"

#include <unistd.h>

#include <sstream>

namespace dsr::cli {

void CpuList::Declare(po::options_description& into) const {
  into.add_options()(name, po::value<std::string>()->default_value(fallback), help);
}

config::CpuAffinity CpuList::Parse(const std::string& text, long cpus) const {
  using Kind = config::CpuAffinity::Kind;
  config::CpuAffinity affinity{Kind::kNone, {}, text};
  if (text == "none") return affinity;
  affinity.kind = text == "auto" ? Kind::kAuto : Kind::kList;
  if (affinity.kind == Kind::kAuto) return affinity;
  std::stringstream list(text);
  for (std::string item; std::getline(list, item, ',');) {
    size_t used = 0;
    int cpu = -1;
    try {
      cpu = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || cpu < 0 || cpu >= cpus)
      throw std::invalid_argument("--" + std::string(name) + ": expected none, auto or CPUs in 0.." +
                                  std::to_string(cpus - 1) + ", got '" + text + "'");
    affinity.cpus.push_back(cpu);
  }
  return affinity;
}

void ImpairSpec::Declare(po::options_description& into) const {
  into.add_options()(name, po::value<std::string>(), help);
}

std::optional<TransportImpairment> ImpairSpec::Parse(const std::string& text) const {
  try {
    return ParseImpairment(text);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("--" + std::string(name) + ": " + e.what());
  }
}

std::optional<TransportImpairment> ImpairSpec::From(const CommandLine& cli) const {
  if (!cli.has(name)) return std::nullopt;
  return ReadAt(cli, name, [&] { return Parse(cli.get<std::string>(name)); });
}

namespace {

RunOptionTable MakeTable() {
  using config::CodeLayout;
  using config::Delivery;
  using config::Discovery;
  using config::Mode;
  using config::OnFault;
  using config::RtWrite;
  using config::Scheduling;
  using config::Topics;
  using config::Transport;
  using d = config::DdsDefaults;
  // clang-format off
  return {
    {"domain", d::kDomain, "DDS domain id (0..232)", {}},  // checked by dds::Participant
    {"run-id", std::string(d::kRunId), "run name: part of every topic name and sample, so concurrent runs never mix"},
    {"dds-profile", std::nullopt,
        "Fast DDS XML file; its participant profile 'dsr_participant' (or default profile) "
        "replaces the loopback-only default"},
    {"transport", Transport::kAuto,
        {{"auto", Transport::kAuto}, {"shm+udp", Transport::kShmUdp}, {"shm", Transport::kShm},
         {"udp", Transport::kUdp}},
        "default transports: auto (udp with data-sharing delivery, whose samples travel in shared "
        "memory anyway; shm+udp with transport delivery), shm+udp (shared memory + UDPv4 on "
        "127.0.0.1), shm, or udp"},
    {"discovery", d::kDiscovery,
        {{"server", Discovery::kServer}, {"simple", Discovery::kSimple}, {"graph", Discovery::kGraph}},
        "graph (each agent announces itself only to its neighbours, the source and the monitors, on "
        "ports of a block of participant ids its run claims on the host: discovery grows with the "
        "graph's degree, not n; needs UDP), simple (everyone announces to everyone over loopback "
        "unicast) or server (the source is the run's discovery server on 127.0.0.1, the others its "
        "clients; its work grows with n^2)"},
    {"discovery-port", d::kDiscoveryPort,
        "UDP port of the discovery server on 127.0.0.1 (0: derived from domain and run id, 6800..7299)",
        InRange(0, 65535, false)},
    {"placement", std::nullopt,
        "FILE placing the run's processes on hosts, for --discovery graph over several machines: lines "
        "'ADDRESS WHO...' (WHO: source, monitor, an agent id I or a range I-J; docs/multihost.md). "
        "Each process binds its host's address and announces itself to its peers' hosts; over "
        "several hosts the samples go by UDP and the ports are the domain's first block"},
    {"agents-per-hub", d::kAgentsPerHub,
        "under --discovery graph, the source and the monitor each take one DDS participant per block of "
        "this many agents, in one process (0: one participant each): a participant's discovery work grows "
        "with the participants it talks to, and DDS Security's handshake in Fast DDS 2.9 serves at most "
        "100 of them (docs/design.md)",
        InRange(0, 1000000)},
    {"topics", Topics::kAuto,
        {{"auto", Topics::kAuto}, {"per-receiver", Topics::kPerReceiver}, {"per-sender", Topics::kPerSender}},
        "where agent states travel: per-receiver (one topic, inbox: agent I writes its state once, in "
        "the partitions of its listeners, and reads only its own: one write and one receive thread "
        "per agent and step, 20-50% faster; not with "
        "--secure), per-sender (agent I writes state/I, read by its listeners) or auto "
        "(per-receiver, but per-sender with --secure or --on-fault wait)"},
    {"reliable", "reliable agent-state and source topics (default best-effort, "
        "a lost sample is recovered from the next one or a republish)"},
    {"timeout", 5.0, "longest wait for any one sample [s]; unless given, at least the liveliness"},
    {"liveliness", d::kLivelinessS, "a process whose streams are silent this long is reported lost [s]; "
        "unless given, at least 10 ms x participants (4.02 s for grid:20x20)"},
    {"on-fault", OnFault::kStop, {{"stop", OnFault::kStop}, {"wait", OnFault::kWait}},
        "an agent lost mid-run: stop (every process ends, non-zero, the record kept up to the fault) "
        "or wait (lockstep only: the run pauses until `dsr-agent --id I --resume` takes its place, "
        "then finishes as if nothing happened; a lost source still stops the run)"},
    {"wait-timeout", 120.0,
        "--on-fault wait: longest pause for a lost agent to resume before the run stops [s]"},
    {"ready-timeout", 30.0, "longest wait for the start barrier [s]; unless given, at least 1.5 ms x "
        "participants^2 (242 s for grid:20x20), with --secure 15 ms x participants^2 (156 s for grid:10x10): "
        "a start grows with the square of n"},
    {"no-monitor", "run without a monitor process"},
    {"require-monitor", "the monitor lost (killed, or silent for --liveliness) is a "
        "fault that stops the run, like a lost agent; by default the run goes on without it"},
    {"delivery", d::kDataSharing ? Delivery::kDataSharing : Delivery::kTransport,
        {{"data-sharing", Delivery::kDataSharing}, {"transport", Delivery::kTransport}},
        "how agent states travel on one host: data-sharing (Fast DDS zero-copy pools) or "
        "transport (shared-memory/UDP messages). Unless --delivery or --transport is given, a run of "
        "more than 250 processes per CPU goes by transport over UDP: Fast DDS 2.9 gives up on a "
        "shared-memory lock after 1 s, and on a crowded host a holder can wait longer for the CPU"},
    {"mode", Mode::kLockstep, {{"lockstep", Mode::kLockstep}, {"realtime", Mode::kRealtime}},
        "lockstep (step k+1 once every input of step k is in: bit-identical to dsr-sim) or "
        "realtime (every agent updates on its own clock every dt with the latest inputs it has)"},
    {"rt-priority", 20,
        "real-time mode: SCHED_FIFO priority of the clock thread (1..99, 0 = normal scheduling; "
        "without the privilege it warns and runs normally)",
        InRange(0, 99)},
    {"rt-write", RtWrite::kClock, {{"thread", RtWrite::kThread}, {"clock", RtWrite::kClock}},
        "real-time mode: who writes an agent's new state: clock (the clock thread itself, as soon "
        "as it has it) or thread (a writer thread of normal scheduling, once the clocks of the "
        "tick have run)"},
    {"secure", std::string(),
        "DDS Security from DIR, made by security/make-security.sh: only processes with a certificate "
        "of its CA join, each process may use only its own topics, discovery and control are "
        "encrypted, the streams as DIR's governance says. Defaults to --transport udp and --discovery "
        "graph (Fast DDS 2.9 has no secure discovery server); data sharing only on unprotected topics"},
    {"scheduling", Scheduling::kBatch, {{"batch", Scheduling::kBatch}, {"normal", Scheduling::kNormal}},
        "batch (every thread of the process SCHED_BATCH: a receive thread woken by a sample does not "
        "preempt the thread that wrote it, so a writer finishes its step's writes and a reader takes "
        "several samples per wake-up) or normal; the real-time clock thread is SCHED_FIFO either way"},
    {"cpu-affinity", "auto",
        "auto (agents on the cores of a spectral split of the graph, the source with its pinned "
        "agent: a lockstep's wake-ups then stay on one core), none (the scheduler places them) or a "
        "CPU list like 0,1"},
    {"code-layout", CodeLayout::kAuto,
        {{"auto", CodeLayout::kAuto}, {"shared", CodeLayout::kShared}, {"random", CodeLayout::kRandom}},
        "shared (the program maps its code and libraries at the same addresses as every other "
        "program of the run, as setarch -R: the CPU's branch predictors then carry over from one "
        "process to the next on a core, 30% faster lockstep with the agents started one by one), "
        "random (the kernel's address-space randomization, the hardening against memory-corruption "
        "exploits) or auto (shared, but random with --secure)"},
    {"impair",
        "loss=P,delay=MS,jitter=MS,seed=S (each key optional): drop each state or source datagram this "
        "process sends with probability P, and send the others after a delay uniform in "
        "[delay-jitter, delay+jitter] ms, seeded by S and the participant id; discovery, heartbeats and "
        "ACKNACKs pass untouched; then ';at=S,loss=P,delay=MS,jitter=MS' phases change the link S s after the "
        "process's first impaired datagram. Runs over UDPv4 only with transport delivery (see docs/impairments.md)"},
    {"interop", "let any RTPS implementation (Cyclone DDS, RTI, ROS 2 tools) discover and read the run: "
        "--discovery simple, --topics per-sender, --delivery transport, UDP kept (see docs/interop.md; "
        "every process of the run must say it)"},
    {"ros2-names", "topics and types under ROS 2's names (rt/dsr/<run id, '-' and '.' as '_'>/state/agent_5, "
        "dsr_msgs::msg::dds_::AgentState_), so ROS 2 tools can list and echo the run (with --interop)"},
  };
  // clang-format on
}

}  // namespace

void RunOptionTable::Declare(po::options_description& into) const {
  domain.Declare(into);
  run_id.Declare(into);
  dds_profile.Declare(into);
  transport.Declare(into);
  discovery.Declare(into);
  discovery_port.Declare(into);
  placement.Declare(into);
  agents_per_hub.Declare(into);
  topics.Declare(into);
  reliable.Declare(into);
  timeout.Declare(into);
  liveliness.Declare(into);
  on_fault.Declare(into);
  wait_timeout.Declare(into);
  ready_timeout.Declare(into);
  no_monitor.Declare(into);
  require_monitor.Declare(into);
  delivery.Declare(into);
  mode.Declare(into);
  rt_priority.Declare(into);
  rt_write.Declare(into);
  secure.Declare(into);
  scheduling.Declare(into);
  cpu_affinity.Declare(into);
  code_layout.Declare(into);
  impair.Declare(into);
  interop.Declare(into);
  ros2_names.Declare(into);
}

config::RunSettings RunOptionTable::From(const CommandLine& cli) const {
  config::RunSettings r;
  r.domain = domain.From(cli);
  r.run_id = run_id.From(cli);
  r.dds_profile = dds_profile.From(cli);
  r.transport = transport.From(cli);
  r.discovery = discovery.From(cli);
  r.discovery_port = discovery_port.From(cli);
  r.placement = placement.From(cli);
  r.agents_per_hub = agents_per_hub.From(cli);
  r.topics = topics.From(cli);
  r.reliable = reliable.From(cli);
  r.timeout = timeout.From(cli);
  r.liveliness = liveliness.From(cli);
  r.on_fault = on_fault.From(cli);
  r.wait_timeout = wait_timeout.From(cli);
  r.ready_timeout = ready_timeout.From(cli);
  r.no_monitor = no_monitor.From(cli);
  r.require_monitor = require_monitor.From(cli);
  r.delivery = delivery.From(cli);
  r.mode = mode.From(cli);
  r.rt_priority = rt_priority.From(cli);
  r.rt_write = rt_write.From(cli);
  r.secure = secure.From(cli);
  r.scheduling = scheduling.From(cli);
  r.cpu_affinity = cpu_affinity.From(cli, sysconf(_SC_NPROCESSORS_ONLN));
  r.code_layout = code_layout.From(cli);
  r.impair = impair.From(cli);
  r.interop = interop.From(cli);
  r.ros2_names = ros2_names.From(cli);
  r.given.transport = !cli.defaulted(transport.name);
  r.given.discovery = !cli.defaulted(discovery.name);
  r.given.delivery = !cli.defaulted(delivery.name);
  r.given.timeout = !cli.defaulted(timeout.name);
  r.given.liveliness = !cli.defaulted(liveliness.name);
  r.given.ready_timeout = !cli.defaulted(ready_timeout.name);
  r.given.scheduling = !cli.defaulted(scheduling.name);
  r.given.cpu_affinity = !cli.defaulted(cpu_affinity.name);
  return r;
}

const RunOptionTable& RunOptions() {
  static const RunOptionTable table = MakeTable();
  return table;
}

}  // namespace dsr::cli
