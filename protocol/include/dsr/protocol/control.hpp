#pragma once
// What the run-control topics have brought, as plain values (dds::RunControl keeps them).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "dsr/protocol/timing.hpp"

namespace dsr::protocol {

/// What every process of a run must agree on besides the scenario: the run, its waits and its
/// modes (the fingerprint covers the modes). Each role's config starts from it.
struct RunMode {
  std::uint64_t run = 0;  ///< the run's hash, carried by every sample
  Timing timing;
  bool realtime = false;         ///< --mode realtime
  bool wait_on_fault = false;    ///< --on-fault wait
  bool expect_monitor = true;    ///< not --no-monitor
  bool require_monitor = false;  ///< --require-monitor
  bool per_receiver = false;     ///< --topics: one inbox per reader
};

/// A paused run (--on-fault wait): pause number `number` waits for agent `agent`; `text` says
/// how it was lost (up: a request, without a number; down: the source's announcement).
struct Pause {
  std::uint32_t agent = 0;
  std::uint32_t number = 0;
  std::string text;
};

/// The coordinator's view of one process of the run (keyed by "agent 7", "source", "monitor").
struct PeerStatus {
  bool ready = false;
  bool finished = false;
  std::int64_t finished_step = 0;
  std::uint64_t instance = 0;  ///< the process accepted for this identity
  std::int64_t started_ns = 0;
  std::uint32_t pid = 0;
};

/// The coordinator: a new process (dsr-agent --resume) took a lost agent's place and is READY.
struct Replacement {
  std::uint32_t agent = 0;
  std::uint64_t instance = 0;
  std::uint32_t pid = 0;
};

/// What came down the control topics to an agent or the monitor, as of now.
struct ControlView {
  bool matched = false;  ///< both control topics matched
  bool go = false;
  std::int64_t start_ns = 0;  ///< GO's start time (real time), ns since the epoch
  bool shutdown = false;
  std::optional<std::string> abort;
  std::optional<std::string> refused;  ///< another process holds this identity
  std::vector<Pause> pauses;           ///< --on-fault wait: announced and not resumed
  bool resumed = false;                ///< dsr-agent --resume: the RESUME naming this process
  /// --beta adaptive: the newest verdict's window (-1: none) and the schedule it announced.
  std::int64_t beta_decided_through = -1;
  std::vector<std::uint64_t> beta_schedule_words;
};

/// The pauses a process follows, from those the source announces (ControlView::pauses).
/// A pause that comes again with another number is a new one.
class PauseFollower {
 public:
  struct Changes {
    std::vector<Pause> begun, ended;
    Time since;  ///< when the run paused, for the ended ones
  };
  /// Takes `announced` as the pauses now in force; returns what began and ended since last time.
  Changes Follow(const std::vector<Pause>& announced, Time now);
  bool paused() const { return !followed_.empty(); }
  /// How long the run has been paused (0 if it is not).
  Duration PausedFor(Time now) const { return paused() ? now - since_ : Duration::zero(); }

 private:
  std::map<std::uint32_t, Pause> followed_;  // by agent
  Time since_;
};

}  // namespace dsr::protocol
