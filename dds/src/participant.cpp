#include "dsr/dds/participant.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantFactoryQos.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <arpa/inet.h>
#include <dirent.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "dsr/dds/impaired_transport.hpp"
#include "dsr/dds/names.hpp"
#include "dsr/dds/wire_transport.hpp"

namespace dsr::dds {

std::uint64_t RunIdHash(const std::string& run_id) {
  std::uint64_t hash = 14695981039346656037ull;  // FNV-1a
  for (unsigned char c : run_id) hash = (hash ^ c) * 1099511628211ull;
  return hash;
}

void Signal::Notify() {
  {
    sync::MutexLock lock(mutex_);
    ++generation_;
  }
  changed_.NotifyAll();
}

std::uint64_t Signal::generation() {
  sync::MutexLock lock(mutex_);
  return generation_;
}

void Signal::WaitPast(std::uint64_t seen, sync::SteadyTime deadline) {
  sync::MutexLock lock(mutex_);
  while (generation_ == seen && changed_.WaitUntil(mutex_, deadline)) {
  }
}

bool Signal::WaitUntil(const std::function<bool()>& ready, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    const std::uint64_t seen = generation();
    // Evaluated unlocked: a predicate taking a node's lock while a callback holding that lock
    // notifies would otherwise deadlock (seen with 102 processes). The last look, at the deadline,
    // is unlocked too: evaluated under this lock, it deadlocked a monitor whose record callback
    // was notifying (seen once, hung 18 min).
    if (ready()) return true;
    if (std::chrono::steady_clock::now() >= deadline) return false;
    WaitPast(seen, deadline);
  }
}

int DiscoveryPort(const DdsOptions& options) {
  if (options.discovery_port != 0) return options.discovery_port;
  // Below Fast DDS's own port range (7400 and up), one of 500 per domain and run id.
  return 6800 + static_cast<int>((RunIdHash(options.run_id) + static_cast<std::uint64_t>(options.domain)) % 500);
}

DdsOptions WithParticipantId(DdsOptions options, int participant_id) {
  options.participant_id = participant_id;
  return options;
}

protocol::ParticipantLayout LayoutOf(const DdsOptions& options, int agents) {
  return protocol::ParticipantLayout(agents, options.agents_per_hub);
}

DdsOptions WithPeers(DdsOptions options, std::vector<int> peers) {
  options.peers = std::move(peers);
  return options;
}

SecurityFiles SecurityFilesOf(const DdsOptions& options) {
  if (options.identity.empty())
    throw std::invalid_argument("--secure: this program has no DDS Security identity");
  const std::string dir = options.secure_dir + "/";
  const std::string own = dir + options.identity + "/";
  SecurityFiles files{dir + "ca.cert.pem", dir + "governance.smime", own + "cert.pem", own + "key.pem",
                      own + "permissions.smime"};
  for (const std::string* file :
       {&files.ca, &files.governance, &files.certificate, &files.private_key, &files.permissions})
    if (!std::ifstream(*file))
      throw std::invalid_argument("--secure " + options.secure_dir + ": cannot read " + *file +
                                  " (make the files with security/make-security.sh)");
  return files;
}

namespace {

using eprosima::fastrtps::rtps::IPLocator;
using eprosima::fastrtps::rtps::Locator_t;

Locator_t Loopback(int port = 0) {
  Locator_t locator;
  locator.kind = LOCATOR_KIND_UDPv4;
  IPLocator::setIPv4(locator, 127, 0, 0, 1);
  locator.port = static_cast<uint32_t>(port);  // 0: the well-known port of this participant
  return locator;
}

// The server's GUID prefix, which its clients must know: derived from the run id.
eprosima::fastrtps::rtps::GuidPrefix_t ServerPrefix(const DdsOptions& options) {
  eprosima::fastrtps::rtps::GuidPrefix_t prefix;
  const std::uint64_t hash = RunIdHash(options.run_id + "/discovery");
  const char tag[4] = {'D', 'S', 'R', 's'};
  for (int i = 0; i < 4; ++i) prefix.value[i] = static_cast<eprosima::fastrtps::rtps::octet>(tag[i]);
  for (int i = 0; i < 8; ++i)
    prefix.value[4 + i] = static_cast<eprosima::fastrtps::rtps::octet>((hash >> (8 * i)) & 0xff);
  return prefix;
}

void UseDiscoveryServer(const DdsOptions& options, fdds::DomainParticipantQos& qos) {
  using eprosima::fastrtps::rtps::DiscoveryProtocol_t;
  auto& builtin = qos.wire_protocol().builtin;
  const int port = DiscoveryPort(options);
  builtin.initialPeersList.clear();
  builtin.metatrafficUnicastLocatorList.clear();
  if (options.discovery_server) {
    builtin.discovery_config.discoveryProtocol = DiscoveryProtocol_t::SERVER;
    qos.wire_protocol().prefix = ServerPrefix(options);
    builtin.metatrafficUnicastLocatorList.push_back(Loopback(port));
  } else {
    builtin.discovery_config.discoveryProtocol = DiscoveryProtocol_t::CLIENT;
    builtin.metatrafficUnicastLocatorList.push_back(Loopback());
    eprosima::fastdds::rtps::RemoteServerAttributes server;
    server.guidPrefix = ServerPrefix(options);
    server.metatrafficUnicastLocatorList.push_back(Loopback(port));
    builtin.discovery_config.m_DiscoveryServers.push_back(server);
  }
  // A client started before the server asks again every 100 ms, not 450.
  builtin.discovery_config.discoveryServer_client_syncperiod = eprosima::fastrtps::Duration_t(0, 100000000);
}

// Participant `id`'s unicast locator: its host's address from the placement, else loopback.
Locator_t HostOf(const DdsOptions& options, int id, int port = 0) {
  Locator_t locator = Loopback(port);
  if (id >= 0 && static_cast<std::size_t>(id) < options.placement.address_of.size())
    IPLocator::setIPv4(locator, options.placement.address_of[static_cast<std::size_t>(id)]);
  return locator;
}

// This participant's own address: its host's under a placement, else 127.0.0.1.
std::string OwnAddress(const DdsOptions& options) {
  return IPLocator::ip_to_string(HostOf(options, options.participant_id));
}

// The IPv4 addresses of this host's interfaces.
std::vector<std::string> HostAddresses() {
  std::vector<std::string> addresses;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return addresses;
  for (const ifaddrs* i = list; i; i = i->ifa_next) {
    if (!i->ifa_addr || i->ifa_addr->sa_family != AF_INET) continue;
    char text[INET_ADDRSTRLEN] = {};
    inet_ntop(AF_INET, &reinterpret_cast<const sockaddr_in*>(i->ifa_addr)->sin_addr, text, sizeof text);
    addresses.emplace_back(text);
  }
  freeifaddrs(list);
  return addresses;
}

// A participant placed on an address this host does not have would bind nothing and hear no one
// (Fast DDS 2.9 drops a whitelist entry it cannot find, silently): refused at once.
void CheckPlacedHere(const DdsOptions& options) {
  if (options.placement.empty() || options.participant_id < 0) return;
  const std::string own = OwnAddress(options);
  const std::vector<std::string> here = HostAddresses();
  if (std::find(here.begin(), here.end(), own) != here.end()) return;
  std::string list;
  for (const auto& address : here) list += (list.empty() ? "" : ", ") + address;
  const std::string who = LayoutOf(options, options.placement.agents).WhoIs(options.participant_id);
  throw std::invalid_argument("--placement: " + who + " is placed on " + own +
                              ", which is not an address of this host (it has " + list + ")");
}

// --discovery graph: the initial peers are the metatraffic ports of the participants this one
// talks to, not every id up to `participants`. Simple discovery then stays among them: a
// participant answers who announced itself, and nobody relays what it heard. With every id as
// an initial peer, each announcement goes to every id up to `participants` (410 for grid:20x20),
// and every participant exchanges endpoints with every other.
void AnnounceToPeers(const DdsOptions& options, fdds::DomainParticipantQos& qos) {
  const auto& port = qos.wire_protocol().port;
  auto& peers = qos.wire_protocol().builtin.initialPeersList;
  for (int id : options.peers)  // the port Fast DDS gives participant `id` for its metatraffic
    peers.push_back(HostOf(options, id,
                           static_cast<int>(port.getUnicastPort(static_cast<std::uint32_t>(options.domain),
                                                                static_cast<std::uint32_t>(options.first_id + id)))));
}

// How a participant announces itself while a run starts. With the peers of --discovery graph or
// simple, whoever starts later announces itself to the earlier ones, which answer at once: a few
// announcements cover a lost datagram, and the periodic one (Fast DDS's 3 s) the rest; a run whose
// processes start over minutes (one by one, on several hosts) needs no more. The discovery server's
// clients ask the server again every 100 ms instead (UseDiscoveryServer), announcing for the whole
// start-up window, as a server that starts late must still hear of them.
void AnnounceForStart(const DdsOptions& options, eprosima::fastrtps::rtps::DiscoverySettings& discovery) {
  using eprosima::fastrtps::Duration_t;
  if (options.discovery == Discovery::kServer) {
    discovery.initial_announcements.count = 30;
    discovery.initial_announcements.period = Duration_t(0, 100000000);
    discovery.leaseDuration_announcementperiod = Duration_t(1, 0);
    return;
  }
  discovery.initial_announcements.count = 5;
  discovery.initial_announcements.period = Duration_t(0, 200000000);
  discovery.leaseDuration_announcementperiod = Duration_t(3, 0);
}

// Shared memory plus UDPv4 bound to 127.0.0.1, unicast discovery, no multicast anywhere.
fdds::DomainParticipantQos SafeDefaultQos(const DdsOptions& options, const std::string& name) {
  fdds::DomainParticipantQos qos;
  qos.name(name);
  auto& transport = qos.transport();
  transport.use_builtin_transports = false;
  const bool shm = options.transport != Transport::kUdp;
  const bool udp = options.transport != Transport::kShm;
  if (shm) {
    auto descriptor = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
    descriptor->segment_size(256 * 1024);  // our samples are tens of bytes; 512 KB is the default
    // A port holds 512 messages by default: the source's and the monitor's discovery ports each
    // take a burst from every participant at once.
    descriptor->port_queue_capacity(std::max<uint32_t>(512, 8 * static_cast<uint32_t>(options.participants)));
    transport.user_transports.push_back(descriptor);
  }
  // A send buffer per sending thread is the default guess: start with two, grow if needed.
  qos.allocation().send_buffers.preallocated_number = 2;
  qos.allocation().send_buffers.dynamic = true;
  auto& builtin = qos.wire_protocol().builtin;
  AnnounceForStart(options, builtin.discovery_config);
  // The writer liveliness protocol asserts AUTOMATIC and MANUAL_BY_PARTICIPANT liveliness, which no
  // endpoint here uses (a process is judged by its streams: dds_options.hpp, StreamQos): without
  // it, two reliable builtin endpoints fewer to match with every peer (13% of a grid:20x20 start's
  // datagrams were its heartbeats and acknowledgements).
  builtin.use_WriterLivelinessProtocol = false;
  if (udp) {
    auto descriptor = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    descriptor->interfaceWhiteList = {OwnAddress(options)};
    descriptor->maxInitialPeersRange = static_cast<uint32_t>(options.participants);
    // Discovery arrives in bursts (the server relays every endpoint to every client): with the
    // 208 KiB default, 10% of datagrams were dropped for a full receive buffer at 102 processes.
    // The kernel caps this at net.core.rmem_max.
    descriptor->receiveBufferSize = 4u << 20;
    descriptor->sendBufferSize = 1u << 20;
    transport.user_transports.push_back(descriptor);
    // With an explicit unicast metatraffic locator and an empty multicast list, Fast DDS adds
    // no multicast locator; the initial peer reaches every participant id on loopback.
    builtin.metatrafficUnicastLocatorList.push_back(HostOf(options, options.participant_id));
    builtin.avoid_builtin_multicast = true;
    if (options.discovery == Discovery::kGraph && !options.peers.empty())
      AnnounceToPeers(options, qos);
    else
      builtin.initialPeersList.push_back(Loopback());
  }
  if (options.discovery == Discovery::kServer) {
    if (!udp)
      throw std::invalid_argument("--discovery server runs over UDPv4: use --transport shm+udp or udp, "
                                  "or --discovery simple");
    UseDiscoveryServer(options, qos);
  }
  return qos;
}

// Fast DDS 2.9 takes "file://" followed by the path (the plugins reject "file:/...").
std::string FileUri(const std::string& path) { return "file://" + std::filesystem::absolute(path).string(); }

// The builtin plugins of DDS Security: PKI-DH authentication, permissions checked against the
// signed governance and permissions documents, AES-GCM-GMAC for what the governance protects.
void AddSecurity(const SecurityFiles& files, fdds::DomainParticipantQos& qos) {
  auto& properties = qos.properties().properties();
  auto add_file = [&](const std::string& name, const std::string& path) {
    properties.emplace_back(name, FileUri(path));
  };
  properties.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
  add_file("dds.sec.auth.builtin.PKI-DH.identity_ca", files.ca);
  add_file("dds.sec.auth.builtin.PKI-DH.identity_certificate", files.certificate);
  add_file("dds.sec.auth.builtin.PKI-DH.private_key", files.private_key);
  properties.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
  add_file("dds.sec.access.builtin.Access-Permissions.permissions_ca", files.ca);
  add_file("dds.sec.access.builtin.Access-Permissions.governance", files.governance);
  add_file("dds.sec.access.builtin.Access-Permissions.permissions", files.permissions);
  properties.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

fdds::DomainParticipantQos ProfileQos(const DdsOptions& options, const std::string& name) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  if (factory->load_XML_profiles_file(options.profile_file) != ReturnCode_t::RETCODE_OK)
    throw std::invalid_argument("--dds-profile " + options.profile_file +
                                ": cannot load the Fast DDS XML profile");
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile("dsr_participant", qos) != ReturnCode_t::RETCODE_OK)
    factory->get_default_participant_qos(qos);
  qos.name(name);
  return qos;
}

// Every transport of the participant inside a wire transport (wire_transport.hpp). Fast DDS's
// builtin transports (a profile's default) are left as they are.
void WrapTransports(const DdsOptions& options, fdds::DomainParticipantQos& qos) {
  WireOptions wire;
  // Announcements at most every 250 ms to one destination: the initial ones (every 200 ms) pass,
  // the repeats a burst of discoveries would send do not. The endpoint announcers' heartbeats at
  // most every 500 ms: their periodic ones (every second) pass.
  if (options.discovery != Discovery::kServer) {
    wire.announcement_gap = std::chrono::milliseconds(250);
    wire.heartbeat_gap = std::chrono::milliseconds(500);
  }
  for (auto& descriptor : qos.transport().user_transports) descriptor = WireDescriptor(descriptor, wire);
}

// --impair: every transport of the participant must be UDPv4 (in its wire transport), each then
// wrapped in the impaired transport. Shared memory (and Fast DDS's builtin transports, which
// include it) would carry the states past it.
void ImpairUdp(const DdsOptions& options, const std::shared_ptr<ImpairedTraffic>& traffic,
               fdds::DomainParticipantQos& qos) {
  auto& transport = qos.transport();
  const std::string profile = options.profile_file.empty() ? "" : " with --dds-profile " + options.profile_file;
  if (transport.use_builtin_transports)
    throw std::invalid_argument("--impair: not" + profile +
                                ": its participant uses Fast DDS's builtin transports (shared memory and UDP); "
                                "give it UDPv4 transports only (useBuiltinTransports false)");
  // The run's own id of the participant, not its port block's: the dice of a run stay its own.
  const auto participant_id = static_cast<std::uint64_t>(std::max(0, options.participant_id));
  for (auto& descriptor : transport.user_transports) {
    if (!IsWireOverUdp(descriptor))
      throw std::invalid_argument("--impair: not" + profile +
                                  ": its participant has a transport other than UDPv4 (shared memory?), which "
                                  "would bypass the impaired UDP path");
    descriptor = ImpairedDescriptor(descriptor, *options.impairment, participant_id, traffic);
  }
  if (transport.user_transports.empty())
    throw std::invalid_argument("--impair: not" + profile + ": its participant has no UDPv4 transport to impair");
}

// The factory creates participants disabled (see Participant): once per process.
void CreateDisabled() {
  static std::once_flag once;
  std::call_once(once, [] {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantFactoryQos qos;
    factory->get_qos(qos);
    qos.entity_factory().autoenable_created_entities = false;
    factory->set_qos(qos);
  });
}

// The UDP sockets bound to `port` on this host (their inodes), from /proc/net/udp.
std::set<unsigned long> UdpSocketsOn(int port) {
  std::set<unsigned long> inodes;
  std::ifstream table("/proc/net/udp");
  std::string line;
  std::getline(table, line);  // the header
  while (std::getline(table, line)) {
    std::istringstream fields(line);
    std::string slot, local, remote, state, queues, timer, retransmits, uid, timeout;
    unsigned long inode = 0;
    fields >> slot >> local >> remote >> state >> queues >> timer >> retransmits >> uid >> timeout >> inode;
    const auto colon = local.find(':');
    if (colon != std::string::npos && std::stoi(local.substr(colon + 1), nullptr, 16) == port) inodes.insert(inode);
  }
  return inodes;
}

// The targets of process `pid`'s open files ("self" for this one): paths, "socket:[inode]", ...
std::vector<std::string> OpenFilesOf(const std::string& pid) {
  std::vector<std::string> targets;
  const std::string dir = "/proc/" + pid + "/fd";
  DIR* fds = opendir(dir.c_str());
  if (!fds) return targets;
  char target[4096];
  while (dirent* entry = readdir(fds)) {
    const ssize_t length = readlink((dir + "/" + entry->d_name).c_str(), target, sizeof target - 1);
    if (length > 0) targets.emplace_back(target, static_cast<size_t>(length));
  }
  closedir(fds);
  return targets;
}

// Whether one of this process's sockets is bound to UDP `port`.
bool HoldsPort(int port) {
  DIR* fds = opendir("/proc/self/fd");
  if (!fds) return false;
  bool holds = false;
  while (dirent* entry = readdir(fds)) {
    const int fd = std::atoi(entry->d_name);
    sockaddr_in address{};
    socklen_t length = sizeof address;
    int type = 0;
    socklen_t type_length = sizeof type;
    if (fd > 2 && getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) == 0 &&
        address.sin_family == AF_INET && ntohs(address.sin_port) == port &&
        getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &type_length) == 0 && type == SOCK_DGRAM)
      holds = true;
  }
  closedir(fds);
  return holds;
}

bool HoldsSocketOf(const std::string& pid, const std::set<unsigned long>& inodes) {
  for (const std::string& target : OpenFilesOf(pid)) {
    unsigned long inode = 0;
    if (std::sscanf(target.c_str(), "socket:[%lu]", &inode) == 1 && inodes.count(inode)) return true;
  }
  return false;
}

// The process holding one of `inodes`, "" if none is found (another user's, say).
std::string HolderOf(const std::set<unsigned long>& inodes) {
  DIR* proc = opendir("/proc");
  if (!proc) return "";
  std::string holder;
  while (dirent* entry = readdir(proc)) {
    const std::string pid = entry->d_name;
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    if (HoldsSocketOf(pid, inodes)) {
      holder = pid;
      break;
    }
  }
  closedir(proc);
  return holder;
}

// A process whose well-known ports a live process holds (a second one of this identity: the run
// protocol refuses it by name) takes the claim's spare ids instead of the next id's ports, which
// Fast DDS 2.9 would move it to: those of a peer that may not have started yet (an agent 3 started
// twice took agent 4's, and agent 4 never matched its neighbours).
int OwnOrSpareId(const DdsOptions& options) {
  if (options.spare_id < 0 || options.discovery != Discovery::kGraph || !options.profile_file.empty()) return options.participant_id;
  const eprosima::fastrtps::rtps::PortParameters ports;
  const auto port = ports.getUnicastPort(static_cast<std::uint32_t>(options.domain),
                                         static_cast<std::uint32_t>(options.first_id + options.participant_id));
  return UdpSocketsOn(static_cast<int>(port)).empty() ? options.participant_id : options.spare_id;
}

// The DDS topics whose DATA --impair impairs: the agent states and the source values.
bool IsStreamTopic(const std::string& suffix) {
  auto starts = [&](const char* prefix) { return suffix.rfind(prefix, 0) == 0; };
  return suffix == "source" || suffix == kInboxTopic || starts("state/");
}

}  // namespace

Participant::Participant(const DdsOptions& options, const std::string& name)
    : run_id_(options.run_id), run_hash_(RunIdHash(options.run_id)), naming_(NamingOf(options)), name_(name),
      options_(options) {
  if (options.domain < 0 || options.domain > 232)
    throw std::invalid_argument("--domain: must be in 0..232, got " + std::to_string(options.domain));
  if (run_id_.empty() || run_id_.size() > 64 ||
      run_id_.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.") !=
          std::string::npos)
    throw std::invalid_argument("--run-id: 1..64 characters of [A-Za-z0-9_.-], got '" + run_id_ + "'");
  if (naming_ == Naming::kRos2) Ros2RunToken(run_id_);  // a run id ROS 2 cannot name is refused now
  CheckPlacedHere(options);
  fdds::DomainParticipantQos qos =
      options.profile_file.empty() ? SafeDefaultQos(options, name) : ProfileQos(options, name);
  if (options.participant_id >= 0) qos.wire_protocol().participant_id = options.first_id + OwnOrSpareId(options);
  WrapTransports(options, qos);
  if (options.impairment) {
    impaired_ = std::make_shared<ImpairedTraffic>();
    ImpairUdp(options, impaired_, qos);
  }
  if (!options.secure_dir.empty()) {
    const SecurityFiles files = SecurityFilesOf(options);
    AddSecurity(files, qos);
    refusal_hint_ = ": not allowed by " + files.permissions + "?";
  }
  CreateDisabled();
  participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
      static_cast<fdds::DomainId_t>(options.domain), qos, &discovery_, fdds::StatusMask::none());
  if (!participant_)
    throw std::runtime_error("cannot create the DDS participant (domain " + std::to_string(options.domain) + ")");
  // Fast DDS 2.9's discovery server announces only the endpoints made after it started: its
  // clients never matched those of a server enabled after them.
  if (options.discovery_server) Enable();
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) throw std::runtime_error("cannot create publisher/subscriber");
}

// Publishers and subscribers are made once per set of partitions: Fast DDS takes PARTITION from
// them, not from an endpoint.
namespace {
template <typename Qos>
Qos InPartitions(Qos qos, const std::vector<std::string>& partitions) {
  for (const std::string& name : partitions) qos.partition().push_back(name.c_str());
  return qos;
}
}  // namespace

fdds::Publisher* Participant::PublisherIn(const std::vector<std::string>& partitions) {
  if (partitions.empty()) return publisher_;
  fdds::Publisher*& publisher = partition_publishers_[partitions];
  if (!publisher)
    publisher = participant_->create_publisher(InPartitions(fdds::PUBLISHER_QOS_DEFAULT, partitions));
  if (!publisher) throw std::runtime_error("cannot create a publisher of " + Described("writers", partitions));
  return publisher;
}

fdds::Subscriber* Participant::SubscriberIn(const std::vector<std::string>& partitions) {
  if (partitions.empty()) return subscriber_;
  fdds::Subscriber*& subscriber = partition_subscribers_[partitions];
  if (!subscriber)
    subscriber = participant_->create_subscriber(InPartitions(fdds::SUBSCRIBER_QOS_DEFAULT, partitions));
  if (!subscriber) throw std::runtime_error("cannot create a subscriber of " + Described("readers", partitions));
  return subscriber;
}

void Participant::Enable() {
  if (enabled_) return;
  if (participant_->enable() != ReturnCode_t::RETCODE_OK) {
    std::string why = "cannot start the DDS participant (domain " + std::to_string(options_.domain) + ")";
    if (!options_.secure_dir.empty())
      why += ": DDS Security refused the files of " + options_.identity + " in " + options_.secure_dir +
             " (certificate not signed by ca.cert.pem, key not matching it, or a document badly signed?)";
    else if (options_.discovery_server && options_.profile_file.empty())
      why += ": is UDP port " + std::to_string(DiscoveryPort(options_)) +
             " on 127.0.0.1 taken (another run with the same domain and run id?); see --discovery-port";
    throw std::runtime_error(why);
  }
  enabled_ = true;
  for (const auto& [endpoint, what] : std::exchange(pending_endpoints_, {}))
    if (!endpoint->is_enabled()) throw std::runtime_error("cannot create " + what + refusal_hint_);
  CheckOwnPorts();
  if (impaired_)
    std::cerr << name_ << ": --impair " << SpecOf(*options_.impairment)
              << ": UDPv4 only and transport delivery (shared memory and data sharing would bypass it); "
                 "impairs the DATA of its state and source writers"
              << std::endl;
  for (const fdds::DataWriter* writer : std::exchange(impaired_writers_, {})) Impair(*writer);
}

// Under --discovery graph a participant must hold its well-known ports itself: Fast DDS 2.9 moves
// one whose port is taken to another, silently, where the announcements of peers that start later
// never arrive (they go to the process holding the port). A process of this run may hold it (a
// second process with one identity, a killed one's place taken too early): the run protocol
// refuses that one by name. Anyone else is another run on these ports: refused at once. (The
// discovery server and simple discovery learn a participant's ports from its announcements.)
void Participant::CheckOwnPorts() const {
  if (options_.discovery != dds::Discovery::kGraph || options_.participant_id < 0 || !options_.profile_file.empty() ||
      options_.transport == Transport::kShm)
    return;
  const eprosima::fastrtps::rtps::PortParameters ports;
  const auto domain = static_cast<std::uint32_t>(options_.domain);
  const auto id = static_cast<std::uint32_t>(options_.first_id + options_.participant_id);
  const std::uint32_t user = ports.portBase + ports.domainIDGain * domain + ports.offsetd3 + ports.participantIDGain * id;
  for (const std::uint32_t port : {ports.getUnicastPort(domain, id), user}) {
    if (HoldsPort(static_cast<int>(port))) continue;
    const std::set<unsigned long> sockets = UdpSocketsOn(static_cast<int>(port));
    const std::string holder = HolderOf(sockets);
    if (holder.empty() && sockets.empty()) continue;  // nobody holds it: Fast DDS did not bind it (no UDP)
    if (!holder.empty() && !options_.claim_file.empty()) {
      const std::vector<std::string> files = OpenFilesOf(holder);
      if (std::find(files.begin(), files.end(), options_.claim_file) != files.end()) continue;  // this run's
    }
    throw std::runtime_error(
        "UDP port " + std::to_string(port) + " of participant " + std::to_string(id) + " in domain " +
        std::to_string(domain) + " is held by " + (holder.empty() ? std::string("another process") : "process " + holder) +
        " (another run in domain " + std::to_string(domain) +
        " or a neighbouring one?): give this run a free --domain (launch/run.sh picks one when none is given)");
  }
}

void Participant::Discovery::on_participant_discovery(
    fdds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) {
  using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
  if (info.status == Status::DISCOVERED_PARTICIPANT) ++known_;
  if (info.status == Status::REMOVED_PARTICIPANT || info.status == Status::DROPPED_PARTICIPANT) --known_;
}

Participant::~Participant() {
  if (!participant_) return;
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  if (impaired_ && impaired_->Any()) std::cerr << name_ << ": --impair: " << impaired_->Account() << std::endl;
}

void Participant::NoteWriter(const std::string& suffix, const fdds::DataWriter& writer) {
  if (!impaired_ || !IsStreamTopic(suffix)) return;
  if (enabled_)
    Impair(writer);
  else
    impaired_writers_.push_back(&writer);  // its GUID comes with Enable()
}

void Participant::NoteEndpoint(const fdds::Entity* endpoint, std::string what) {
  if (!enabled_) pending_endpoints_.emplace_back(endpoint, std::move(what));
}

void Participant::ForgetEndpoint(const fdds::Entity* endpoint) {
  pending_endpoints_.erase(std::remove_if(pending_endpoints_.begin(), pending_endpoints_.end(),
                                          [&](const auto& pending) { return pending.first == endpoint; }),
                           pending_endpoints_.end());
}

void Participant::Impair(const fdds::DataWriter& writer) {
  EntityId entity;
  const auto& id = writer.guid().entityId.value;
  std::copy(std::begin(id), std::end(id), entity.begin());
  impaired_->Impair(entity);
}

void Participant::ReportFailure(const std::string& what) {
  {
    sync::MutexLock lock(failure_mutex_);
    if (failure_) return;
    failure_ = what;
  }
  signal_->Notify();
}

std::optional<std::string> Participant::failure() const {
  sync::MutexLock lock(failure_mutex_);
  return failure_;
}

fdds::Topic* Participant::TopicFor(const std::string& suffix, fdds::TypeSupport type) {
  const std::string name = TopicName(run_id_, suffix, naming_);
  auto found = topics_.find(name);
  if (found != topics_.end()) return found->second;
  // The same type, its CDR layout untouched, under the name ROS 2 gives it on DDS.
  if (naming_ == Naming::kRos2) type->setName(Ros2TypeName(type.get_type_name()).c_str());
  if (!participant_->find_type(type.get_type_name()).get()) type.register_type(participant_);
  fdds::Topic* topic = participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  if (!topic) throw std::runtime_error("cannot create topic " + name);
  topics_.emplace(name, topic);
  return topic;
}

}  // namespace dsr::dds
