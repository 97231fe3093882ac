#pragma once
// The thin DDS layer: a participant with this machine's safe default transports, and
// typed writers and readers that count their matches. No mathematics here.
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dsr/dds/dds_options.hpp"
#include "dsr/dds/names.hpp"
#include "dsr/protocol/participant_ids.hpp"
#include "dsr/sync/mutex.hpp"

namespace dsr::dds {

namespace fdds = eprosima::fastdds::dds;

class ImpairedTraffic;

/// `options` for the participant with this id (see DdsOptions::participant_id).
DdsOptions WithParticipantId(DdsOptions options, int participant_id);
/// Who is who in a run of `agents` agents with these options (the hubs' blocks).
protocol::ParticipantLayout LayoutOf(const DdsOptions& options, int agents);
/// The participant ids that --discovery graph announces this participant to (DdsOptions::peers).
DdsOptions WithPeers(DdsOptions options, std::vector<int> peers);

/// The DDS Security files of `options.identity` under `options.secure_dir`.
struct SecurityFiles {
  std::string ca, governance, certificate, private_key, permissions;
};
/// Throws std::invalid_argument naming the first file that is missing or unreadable.
SecurityFiles SecurityFilesOf(const DdsOptions& options);

/// The discovery server's port for these options.
int DiscoveryPort(const DdsOptions& options);

/// A 64-bit hash of the run id: every sample carries it.
std::uint64_t RunIdHash(const std::string& run_id);

/// Wakes waiters when any match count changes (or anything else worth re-checking).
/// `ready()` runs without the signal's lock held, and Notify() may be called under any lock:
/// DDS callbacks notify while holding their node's lock, and predicates take that lock too.
class Signal {
 public:
  void Notify() EXCLUDES(mutex_);
  /// Waits until `ready()` holds or `timeout` passes; returns ready().
  bool WaitUntil(const std::function<bool()>& ready, std::chrono::milliseconds timeout) EXCLUDES(mutex_);
  /// How many notifications so far: a loop reads it before it looks at its state, then waits
  /// past it (WaitPast), so no notification between the look and the wait is missed.
  std::uint64_t generation() EXCLUDES(mutex_);
  /// Waits for a notification after `seen`, or until `deadline`.
  void WaitPast(std::uint64_t seen, sync::SteadyTime deadline) EXCLUDES(mutex_);
  void WaitPast(std::uint64_t seen, std::chrono::milliseconds timeout) EXCLUDES(mutex_) {
    WaitPast(seen, std::chrono::steady_clock::now() + timeout);
  }

 private:
  sync::Mutex mutex_;
  sync::CondVar changed_;
  std::uint64_t generation_ GUARDED_BY(mutex_) = 0;  // counts notifications: none is lost between check and wait
};

/// Owns the DDS participant. Writers and readers made on it must be destroyed before it.
/// It is created disabled: the endpoints made on it wait, and Enable() starts the participant with
/// all of them, so discovery announces them once instead of one by one (a grid:20x20 start lost
/// seconds to the updates) and no endpoint is made while discovery already runs.
class Participant {
 public:
  Participant(const DdsOptions& options, const std::string& name);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  /// The topic `dsr/<run id>/<suffix>` (or its ROS 2 name, names.hpp), created once per name.
  fdds::Topic* TopicFor(const std::string& suffix, fdds::TypeSupport type);
  /// Starts the participant and every endpoint made on it so far (later ones start as they are
  /// made). With a fixed participant id, throws std::runtime_error naming the port when another
  /// process holds this participant's well-known port (another run in the same domain).
  void Enable();
  bool enabled() const { return enabled_; }
  /// A writer was made on topic `suffix`: under --impair, the DATA of the state and source
  /// writers (state/I, inbox, source) goes through the impaired transport.
  void NoteWriter(const std::string& suffix, const fdds::DataWriter& writer);
  /// An endpoint made before Enable(), described as "a writer on state/5": Fast DDS refuses an
  /// endpoint of a disabled participant (one DDS Security does not permit, say) only as it
  /// enables it, and Enable() then throws "cannot create <what>" and the refusal hint.
  void NoteEndpoint(const fdds::Entity* endpoint, std::string what);
  void ForgetEndpoint(const fdds::Entity* endpoint);
  /// The publisher (subscriber) in DDS partitions `partitions`, made once per set; the default
  /// one for none. An endpoint in partitions matches only those sharing one of them.
  fdds::Publisher* PublisherIn(const std::vector<std::string>& partitions);
  fdds::Subscriber* SubscriberIn(const std::vector<std::string>& partitions);
  std::uint64_t run_hash() const { return run_hash_; }
  const std::string& run_id() const { return run_id_; }
  int domain() const { return static_cast<int>(participant_->get_domain_id()); }
  Signal& signal() { return *signal_; }
  /// This participant's news (matches, control, failures) wakes `home`'s waiters instead: the
  /// further participants of a hub's process (protocol::ParticipantLayout). Before any endpoint.
  void WakeWith(Participant& home) { signal_ = &home.signal(); }
  /// Remote participants discovered and not lost: says whether a stuck start is discovery's.
  int participants_known() const { return known_.load(); }
  /// Why creating an endpoint may have failed, beyond a bad QoS: "" without security.
  const std::string& refusal_hint() const { return refusal_hint_; }
  /// A write or a sample callback threw (Fast DDS 2.9 throws "Interprocess mutex timeout" from a
  /// shared-memory lock that a SIGKILLed process held): the first such failure, kept for the
  /// node to stop on, instead of an exception escaping into a DDS thread and aborting.
  void ReportFailure(const std::string& what) EXCLUDES(failure_mutex_);
  std::optional<std::string> failure() const EXCLUDES(failure_mutex_);

 private:
  void CheckOwnPorts() const;
  void Impair(const fdds::DataWriter& writer);
  // Counts remote participants; only the participant-level callback, nothing else.
  class Discovery : public fdds::DomainParticipantListener {
   public:
    explicit Discovery(std::atomic<int>& known) : known_(known) {}
    void on_participant_discovery(fdds::DomainParticipant*,
                                  eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;

   private:
    std::atomic<int>& known_;
  };
  std::atomic<int> known_{0};
  Discovery discovery_{known_};
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::map<std::vector<std::string>, fdds::Publisher*> partition_publishers_;
  std::map<std::vector<std::string>, fdds::Subscriber*> partition_subscribers_;
  std::string run_id_;
  std::uint64_t run_hash_;
  Naming naming_;
  std::map<std::string, fdds::Topic*> topics_;
  Signal own_signal_;
  Signal* signal_ = &own_signal_;
  std::string refusal_hint_;
  std::string name_;
  DdsOptions options_;
  bool enabled_ = false;
  std::shared_ptr<ImpairedTraffic> impaired_;  // null without --impair
  std::vector<const fdds::DataWriter*> impaired_writers_;  // noted before Enable(): no GUID yet
  std::vector<std::pair<const fdds::Entity*, std::string>> pending_endpoints_;  // made before Enable()
  mutable sync::Mutex failure_mutex_;
  std::optional<std::string> failure_ GUARDED_BY(failure_mutex_);
};

}  // namespace dsr::dds
