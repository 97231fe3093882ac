#include "dsr/dds/participant.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "dsr/dds/impaired_transport.hpp"
#include "dsr/dds/names.hpp"
#include "dsr/dds/serialized_transport.hpp"

namespace dsr::dds {

std::uint64_t RunIdHash(const std::string& run_id) {
  std::uint64_t hash = 14695981039346656037ull;  // FNV-1a
  for (unsigned char c : run_id) hash = (hash ^ c) * 1099511628211ull;
  return hash;
}

void Signal::Notify() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++generation_;
  }
  changed_.notify_all();
}

std::uint64_t Signal::generation() {
  std::lock_guard<std::mutex> lock(mutex_);
  return generation_;
}

void Signal::WaitPast(std::uint64_t seen, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait_for(lock, timeout, [&] { return generation_ != seen; });
}

bool Signal::WaitUntil(const std::function<bool()>& ready, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    std::uint64_t seen;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      seen = generation_;
    }
    // Evaluated unlocked: a predicate taking a node's lock while a callback holding that lock
    // notifies would otherwise deadlock (seen with 102 processes).
    if (ready()) return true;
    std::unique_lock<std::mutex> lock(mutex_);
    if (!changed_.wait_until(lock, deadline, [&] { return generation_ != seen; })) {
      lock.unlock();  // the last look, unlocked too: evaluated under this lock, it deadlocked a
      return ready();  // monitor whose record callback was notifying (seen once, hung 18 min)
    }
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

// --discovery graph: the initial peers are the metatraffic ports of the participants this one
// talks to, not every id up to `participants`. Simple discovery then stays among them: a
// participant answers who announced itself, and nobody relays what it heard. With every id as
// an initial peer, each announcement goes to every id up to `participants` (410 for grid:20x20),
// and every participant exchanges endpoints with every other.
void AnnounceToPeers(const DdsOptions& options, fdds::DomainParticipantQos& qos) {
  const auto& port = qos.wire_protocol().port;
  auto& peers = qos.wire_protocol().builtin.initialPeersList;
  for (int id : options.peers)  // the port Fast DDS gives participant `id` for its metatraffic
    peers.push_back(Loopback(static_cast<int>(
        port.getUnicastPort(static_cast<std::uint32_t>(options.domain), static_cast<std::uint32_t>(id)))));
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
  // Processes of one run start over a second or more on a busy machine. Fast DDS announces itself
  // 5 times in 0.5 s, then every 3 s: a late starter then waits up to 3 s to hear of the early
  // ones. Announce quickly for the whole start-up window instead.
  builtin.discovery_config.initial_announcements.count = 30;
  builtin.discovery_config.initial_announcements.period = eprosima::fastrtps::Duration_t(0, 100000000);
  builtin.discovery_config.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(1, 0);
  if (udp) {
    auto descriptor = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    descriptor->interfaceWhiteList = {"127.0.0.1"};
    descriptor->maxInitialPeersRange = static_cast<uint32_t>(options.participants);
    // Discovery arrives in bursts (the server relays every endpoint to every client): with the
    // 208 KiB default, 10% of datagrams were dropped for a full receive buffer at 102 processes.
    // The kernel caps this at net.core.rmem_max.
    descriptor->receiveBufferSize = 4u << 20;
    descriptor->sendBufferSize = 1u << 20;
    transport.user_transports.push_back(descriptor);
    // With an explicit unicast metatraffic locator and an empty multicast list, Fast DDS adds
    // no multicast locator; the initial peer reaches every participant id on loopback.
    builtin.metatrafficUnicastLocatorList.push_back(Loopback());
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

// --impair: every transport of the participant must be UDPv4, each then wrapped in the impaired
// transport. Shared memory (and Fast DDS's builtin transports, which include it) would carry the
// states past it.
void ImpairUdp(const DdsOptions& options, const std::shared_ptr<ImpairedTraffic>& traffic,
               fdds::DomainParticipantQos& qos) {
  auto& transport = qos.transport();
  const std::string profile = options.profile_file.empty() ? "" : " with --dds-profile " + options.profile_file;
  if (transport.use_builtin_transports)
    throw std::invalid_argument("--impair: not" + profile +
                                ": its participant uses Fast DDS's builtin transports (shared memory and UDP); "
                                "give it UDPv4 transports only (useBuiltinTransports false)");
  const auto participant_id = static_cast<std::uint64_t>(std::max(0, qos.wire_protocol().participant_id));
  for (auto& descriptor : transport.user_transports) {
    if (!std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(descriptor))
      throw std::invalid_argument("--impair: not" + profile +
                                  ": its participant has a transport other than UDPv4 (shared memory?), which "
                                  "would bypass the impaired UDP path");
    descriptor = ImpairedDescriptor(descriptor, *options.impairment, participant_id, traffic);
  }
  if (transport.user_transports.empty())
    throw std::invalid_argument("--impair: not" + profile + ": its participant has no UDPv4 transport to impair");
}

// Every UDPv4 transport of the participant opens and sends under one lock (serialized_transport.hpp);
// the impaired ones already do.
void SerializeUdp(fdds::DomainParticipantQos& qos) {
  for (auto& descriptor : qos.transport().user_transports)
    if (std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(descriptor))
      descriptor = SerializedDescriptor(descriptor);
}

// The DDS topics whose DATA --impair impairs: the agent states and the source values.
bool IsStreamTopic(const std::string& suffix) {
  auto starts = [&](const char* prefix) { return suffix.rfind(prefix, 0) == 0; };
  return suffix == "source" || starts("state/") || starts("inbox/");
}

}  // namespace

Participant::Participant(const DdsOptions& options, const std::string& name)
    : run_id_(options.run_id), run_hash_(RunIdHash(options.run_id)), naming_(NamingOf(options)), name_(name) {
  if (options.domain < 0 || options.domain > 232)
    throw std::invalid_argument("--domain: must be in 0..232, got " + std::to_string(options.domain));
  if (run_id_.empty() || run_id_.size() > 64 ||
      run_id_.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.") !=
          std::string::npos)
    throw std::invalid_argument("--run-id: 1..64 characters of [A-Za-z0-9_.-], got '" + run_id_ + "'");
  if (naming_ == Naming::kRos2) Ros2RunToken(run_id_);  // a run id ROS 2 cannot name is refused now
  fdds::DomainParticipantQos qos =
      options.profile_file.empty() ? SafeDefaultQos(options, name) : ProfileQos(options, name);
  if (options.participant_id >= 0) qos.wire_protocol().participant_id = options.participant_id;
  if (options.impairment) {
    impaired_ = std::make_shared<ImpairedTraffic>();
    ImpairUdp(options, impaired_, qos);
  }
  SerializeUdp(qos);
  const bool secure = !options.secure_dir.empty();
  if (secure) {
    const SecurityFiles files = SecurityFilesOf(options);
    AddSecurity(files, qos);
    refusal_hint_ = ": not allowed by " + files.permissions + "?";
  }
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(options.domain), qos, &discovery_,
                                             fdds::StatusMask::none());
  if (!participant_) {
    std::string why = "cannot create the DDS participant (domain " + std::to_string(options.domain) + ")";
    if (secure)
      why += ": DDS Security refused the files of " + options.identity + " in " + options.secure_dir +
             " (certificate not signed by ca.cert.pem, key not matching it, or a document badly signed?)";
    else if (options.discovery_server && options.profile_file.empty())
      why += ": is UDP port " + std::to_string(DiscoveryPort(options)) +
             " on 127.0.0.1 taken (another run with the same domain and run id?); see --discovery-port";
    throw std::runtime_error(why);
  }
  if (impaired_)
    std::cerr << name_ << ": --impair " << SpecOf(*options.impairment)
              << ": UDPv4 only and transport delivery (shared memory and data sharing would bypass it); "
                 "impairs the DATA of its state and source writers"
              << std::endl;
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) throw std::runtime_error("cannot create publisher/subscriber");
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
  EntityId entity;
  const auto& id = writer.guid().entityId.value;
  std::copy(std::begin(id), std::end(id), entity.begin());
  impaired_->Impair(entity);
}

void Participant::ReportFailure(const std::string& what) {
  {
    std::lock_guard<std::mutex> lock(failure_mutex_);
    if (failure_) return;
    failure_ = what;
  }
  signal_.Notify();
}

std::optional<std::string> Participant::failure() const {
  std::lock_guard<std::mutex> lock(failure_mutex_);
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
