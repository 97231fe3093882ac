#pragma once
// The run-control protocol's bookkeeping, free of DDS: what each message on the control topics
// means to the process that reads it. The coordinator (the source) keeps one process instance
// per identity and refuses any other (the later-started one before GO, the newcomer after),
// lets a new process take a lost agent's place during a pause, and names the accepted
// instances in GO; everyone checks the run's fingerprint and that there is one source.
// dds::RunControl is its shell: it converts the samples, holds the lock and writes.
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "dsr/protocol/control.hpp"
#include "dsr/protocol/effects.hpp"

namespace dsr::protocol {

enum class Role : std::uint32_t { kAgent = 0, kSource = 1, kMonitor = 2 };

/// "agent 7", "source", "monitor": the keys of the coordinator's book.
std::string PeerName(Role role, std::uint32_t id);

/// A sample of the control topics (dsr_msgs::Control, idl/dsr_messages.idl), field by field.
struct ControlMsg {
  /// In the IDL's order (ControlKind).
  enum class Kind { kReady, kGo, kFinished, kShutdown, kAbort, kRefuse, kPause, kResume, kSummary, kBeta };
  std::uint64_t run = 0;
  std::uint64_t fingerprint = 0;
  Kind kind = Kind::kReady;
  std::uint32_t sender_role = 0;
  std::uint32_t sender_id = 0;
  std::int64_t step = 0;
  std::int64_t time_ns = 0;  ///< GO: when step 0 starts (real time)
  std::string text;
  std::uint64_t instance = 0;  ///< the sender's process: a random token drawn at its start
  std::int64_t started_ns = 0;
  std::uint32_t pid = 0;
  /// GO: the accepted ones; REFUSE, RESUME: the one meant; SUMMARY, BETA: their words (beta_control.hpp)
  std::vector<std::uint64_t> instances;
  std::uint32_t subject = 0;             ///< PAUSE, RESUME: the agent lost or back
  std::uint32_t pause = 0;               ///< PAUSE, RESUME: which pause
};

/// Who reads: this process.
struct ControlSelf {
  Role role = Role::kAgent;
  std::uint32_t id = 0;
  std::uint64_t fingerprint = 0;
  bool coordinator = false;
  std::uint64_t instance = 0;
  std::uint64_t run = 0;  ///< the run's hash: messages of other runs are ignored
  std::string run_id;     ///< for messages
  int domain = 0;
};

class ControlBook {
 public:
  explicit ControlBook(ControlSelf self) : self_(std::move(self)) {}

  /// What handling a message asks of the shell.
  struct Outcome {
    /// Coordinator: a REFUSE to send, naming `refused` (the instance), with `text`.
    struct Refusal {
      std::uint64_t refused = 0;
      std::string text;
    };
    std::optional<Refusal> refuse;
    std::vector<LogLine> log;  ///< for stderr: who was refused, who takes a lost one's place
  };
  Outcome Handle(const ControlMsg& c);

  // The coordinator's own messages down.
  /// GO is being sent: from now on the accepted instances are final. Returns them, for GO.
  std::vector<std::uint64_t> GoSent();
  /// PAUSE for `agent`: from now on a new process may take its place.
  void PauseSent(std::uint32_t agent);
  /// RESUME for `agent`: the pause is over, nobody may take its place any more.
  void ResumeSent(std::uint32_t agent);

  /// dsr-agent --resume: the GO that started the run does not name this process.
  void ResumeAs() { resuming_ = true; }
  /// dsr-monitor --join: the GO that started the run does not name it, and that is no refusal.
  void JoinAsObserver() { observer_ = true; }

  // What came down (non-coordinators).
  bool go() const { return go_; }
  std::int64_t start_ns() const { return start_ns_; }
  bool shutdown() const { return shutdown_; }
  bool resumed() const { return resumed_; }
  const std::optional<std::string>& abort_reason() const { return abort_reason_; }
  const std::optional<std::string>& refused() const { return refused_; }
  /// Announced and not resumed yet, by agent.
  std::vector<Pause> pauses() const;

  // What came up (coordinator).
  const std::map<std::string, PeerStatus>& peers() const { return peers_; }
  std::uint64_t InstanceOf(std::uint32_t agent) const;
  std::vector<Pause> TakePauseRequests() { return std::exchange(pause_requests_, {}); }
  std::vector<Replacement> TakeReplacements() { return std::exchange(replacements_, {}); }
  /// RESUME up: agents reported heard again, `text` naming who heard them.
  std::vector<Pause> TakeHeardAgain() { return std::exchange(heard_again_, {}); }
  /// --beta adaptive: the SUMMARY messages that came up since the last call (words unchecked).
  std::vector<ControlMsg> TakeSummaries() { return std::exchange(summaries_, {}); }
  /// --beta adaptive, what came down: the newest verdict's window (-1: none) and its schedule.
  std::int64_t beta_decided_through() const { return beta_decided_through_; }
  const std::vector<std::uint64_t>& beta_schedule_words() const { return beta_schedule_words_; }

 private:
  /// Coordinator: whether `c` comes from the instance accepted for `sender`; fills the outcome's
  /// refusal (the newcomer, or before GO the later-started of the two).
  bool Accept(const std::string& sender, const ControlMsg& c, Outcome& out);
  void Refuse(const std::string& sender, std::uint64_t instance, std::uint32_t pid, Outcome& out);
  /// Others: whether `c` comes from the source this process follows (the first one heard).
  bool FromOurSource(const ControlMsg& c);
  void FingerprintMismatch(const std::string& sender, const ControlMsg& c);
  void Up(const std::string& sender, const ControlMsg& c);    // coordinator
  void Down(const ControlMsg& c);                              // the others
  bool Mine(const ControlMsg& c) const;  // `c` names this process among its instances
  std::string Self() const { return PeerName(self_.role, self_.id); }

  const ControlSelf self_;
  bool go_ = false, shutdown_ = false;
  std::int64_t start_ns_ = 0;
  std::optional<std::string> abort_reason_;
  std::optional<std::string> refused_;
  bool observer_ = false;
  bool resuming_ = false, resumed_ = false;
  std::map<std::uint32_t, Pause> pauses_;        // others: paused for these agents
  std::vector<Pause> pause_requests_;            // coordinator: came up, not yet taken
  std::set<std::string> replaceable_;            // coordinator: lost agents a new process may replace
  std::set<std::string> replacing_;              // coordinator: replaced, not yet READY
  std::vector<Replacement> replacements_;        // coordinator: replaced and READY, not yet taken
  std::vector<Pause> heard_again_;               // coordinator: RESUME up, not yet taken
  std::vector<ControlMsg> summaries_;            // coordinator: SUMMARY up, not yet taken
  std::int64_t beta_decided_through_ = -1;       // others: the newest BETA's window
  std::vector<std::uint64_t> beta_schedule_words_;
  bool go_sent_ = false;                         // coordinator: the accepted instances are final
  std::vector<std::uint64_t> refused_instances_;  // coordinator: each refused once
  std::uint64_t coordinator_instance_ = 0;       // others: the source they follow
  std::uint32_t coordinator_pid_ = 0;
  std::map<std::string, PeerStatus> peers_;
};

}  // namespace dsr::protocol
