#pragma once
// The run-control protocol on two small topics: every process sends READY (its endpoints are all
// matched), FINISHED and ABORT up to the coordinator (the source), which sends GO, SHUTDOWN and
// ABORT down to everyone. Reliable and transient-local: nothing is lost to a late match.
// Every message names its sender's process instance (a random token drawn at start): the
// coordinator keeps one instance per identity and sends REFUSE to any other, and GO lists the
// accepted instances, so a second process started with the same identity never starts.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dsr/dds/endpoints.hpp"
#include "dsr/protocol/control_book.hpp"
#include "dsr/protocol/effects.hpp"
#include "dsr/sync/mutex.hpp"
#include "dsr_messagesPubSubTypes.h"

namespace dsr::dds {

using Role = protocol::Role;
using protocol::PeerName;

/// The shell of protocol::ControlBook: the control topics' endpoints, the lock, the conversions.
class RunControl {
 public:
  using Pause = protocol::Pause;
  using PeerStatus = protocol::PeerStatus;
  using Replacement = protocol::Replacement;

  /// A coordinator reads the up topic and writes the down topic; everyone else the reverse.
  RunControl(Participant& participant, Role role, std::uint32_t id, std::uint64_t fingerprint,
             bool coordinator)
      : RunControl(std::vector<Participant*>{&participant}, role, id, fingerprint, coordinator) {}
  /// The same on each of a hub's participants (protocol::ParticipantLayout): what it sends goes out
  /// on all of them, what comes in on any is one book. The first is the process's own: its signal
  /// wakes on news.
  RunControl(std::vector<Participant*> participants, Role role, std::uint32_t id, std::uint64_t fingerprint,
             bool coordinator);
  ~RunControl() { readers_.clear(); }  // their callbacks use the members below

  /// Every participant's control writer and reader have matched someone.
  bool Matched() const;
  /// Readers our control writer has matched: the coordinator's GO reaches only these.
  int ReadersMatched() const;
  void Send(dsr_msgs::ControlKind kind, std::int64_t step = 0, const std::string& text = "",
            std::int64_t time_ns = 0);
  /// A protocol machine's message: READY, GO, FINISHED, SHUTDOWN, ABORT, PAUSE or RESUME.
  void Send(const protocol::ControlOut& c);
  /// --on-fault wait. Up (anyone): agent `agent` is lost, `text` says how. Down (coordinator):
  /// pause number `pause` waits for agent `agent`; from now on a new process may take its place.
  void SendPause(std::uint32_t agent, std::uint32_t pause, const std::string& text);
  /// Down (coordinator): agent `agent` is back as process `instance`; the run goes on.
  /// Up (anyone): agent `agent`, reported lost, was heard again: it was not lost after all.
  void SendResume(std::uint32_t agent, std::uint32_t pause, std::uint64_t instance);
  /// Waits until what was sent is acknowledged, so it survives this process ending.
  bool Flush(std::chrono::milliseconds timeout);

  // What came down (non-coordinators).
  bool go() const;
  /// The GO's start time (real-time mode), nanoseconds since the epoch.
  std::int64_t start_ns() const;
  bool shutdown() const;
  std::optional<std::string> abort_reason() const;
  /// Set when the coordinator refused this process: another process holds its identity.
  std::optional<std::string> refused() const;
  std::uint64_t instance() const { return instance_; }
  /// A paused run: what came down and has not been resumed yet (non-coordinators), or what came
  /// up since the last call (coordinator: TakePauseRequests).
  std::vector<Pause> pauses() const;
  /// dsr-agent --resume: this process takes the place of a lost agent. The GO that started the
  /// run does not name it: it waits for the RESUME that does.
  void ResumeAs();
  bool resumed() const;
  /// Coordinator: the PAUSE requests that came up since the last call.
  std::vector<Pause> TakePauseRequests();
  /// Coordinator: agents whose new process (dsr-agent --resume) has taken the lost one's place
  /// and is READY, since the last call: (agent id, its instance, its pid).
  std::vector<Replacement> TakeReplacements();
  /// Coordinator: agents reported heard again (RESUME up) since the last call, with who said so.
  std::vector<Pause> TakeHeardAgain();
  /// Coordinator, --beta adaptive: the agents' SUMMARY messages since the last call.
  std::vector<protocol::ControlMsg> TakeSummaries();
  /// --beta adaptive (non-coordinators): the newest verdict's window (-1: none) and its schedule.
  std::int64_t beta_decided_through() const;
  std::vector<std::uint64_t> beta_schedule_words() const;
  /// Coordinator: the process accepted for `agent`, 0 if none.
  std::uint64_t InstanceOf(std::uint32_t agent) const;
  /// A monitor joining a run under way (--join) observes it: the GO that started the run does not
  /// name it, and that does not make it a second monitor to refuse.
  void JoinAsObserver();

  /// What came up (coordinator). Keys are PeerName()s.
  std::map<std::string, PeerStatus> peers() const;

 private:
  void OnControl(const dsr_msgs::Control& c) EXCLUDES(mutex_);
  void Fill(dsr_msgs::Control& c, dsr_msgs::ControlKind kind, std::int64_t step, const std::string& text,
            std::int64_t time_ns) const;

  void Write(dsr_msgs::Control& c) EXCLUDES(mutex_);  // a write may wait for the transport

  Participant& participant_;  // the first
  Role role_;
  std::uint32_t id_;
  std::uint64_t fingerprint_;
  bool coordinator_;
  const std::uint64_t instance_;
  const std::int64_t started_ns_;
  std::vector<std::unique_ptr<Writer<dsr_msgs::ControlPubSubType>>> writers_;  // one per participant
  std::vector<std::unique_ptr<Reader<dsr_msgs::ControlPubSubType>>> readers_;
  mutable sync::Mutex mutex_;
  protocol::ControlBook book_ GUARDED_BY(mutex_);
};

}  // namespace dsr::dds
