#pragma once
// Every deadline of the run protocol, by name. The machines are handed the time with each event
// and compare it with these; they never read a clock.
#include <algorithm>
#include <chrono>

namespace dsr::protocol {

using Clock = std::chrono::steady_clock;
using Time = Clock::time_point;
using Duration = Clock::duration;
using std::chrono::milliseconds;
using std::chrono::seconds;

/// A peer that may have lost our newest sample, or still needs it, hears it again this often
/// while we make no progress; it also judges us alive by that stream. Measured against two
/// alternatives (2026-12-17, grid:5x5, `--impair loss=0.2 --liveliness 3`, 300 steps): waiting
/// four of the network's recent steps instead fed back on itself, since losses slow the steps
/// (the run stalled: a peer silent for 3 s); doubling the wait after each republish took the
/// run from 9 s to 24 s.
constexpr Duration kRepublishAfter = milliseconds(20);
/// Before the first step every agent only waits for matches and GO, and each of those wakes its
/// main thread, as a stop signal does; the look it takes on its own is for the ready timeout and
/// the watchdog. At 20 ms, 400 waiting agents woke 20 000 times a second and kept the 2 cores busy
/// while they were still discovering each other (grid:20x20, 2026-12-22).
constexpr Duration kStartLookEvery = milliseconds(200);
/// How long an ABORT under way is given to reach the others: a dead peer never acknowledges.
constexpr Duration kAbortFlush = milliseconds(300);
/// The real-time clock watches its peers this often: plenty against the 0.8 s silence limit.
constexpr Duration kClockWatchEvery = milliseconds(10);
/// Real time: step 0 starts this long after GO, so every process has heard GO by then.
constexpr Duration kRealTimeStartDelay = milliseconds(300);
/// Real time, --beta adaptive: the source decides a window at the latest this long (and the lead)
/// after its end, with the summaries that came: an agent still silent then is counted as missing.
constexpr Duration kBetaSummaryDeadline = milliseconds(50);
/// Real time, --beta adaptive: a switch takes effect at least kBetaMarginFactor times the
/// summaries' measured lateness plus kBetaMarginExtraSteps after the source's verdict. The
/// lateness (steps from a window's end to the source's slot that held its last summary, the most
/// of that window and the kBetaRealTimeWindowsMerged - 1 before it) is the way up; the verdict's way
/// down is the same kind of control sample, written by one clock thread and read by another before
/// its next update, so twice the way up and two steps cover it on a link that jitters.
constexpr int kBetaMarginFactor = 2;
constexpr int kBetaMarginExtraSteps = 2;
/// Real time: the largest delay in steps the source tunes beta for, before the start (tuning a
/// delay of D steps on grid:5x5 is an eigenvalue problem of 25 (D + 2) per trial beta), and the
/// largest whose stability ceiling it finds (a bisection: cheaper), for a window's tail: at
/// dt = 3 ms with --impair delay=6, p50 2, p90 5, p99 8 steps on the loaded 2-core VM.
constexpr int kBetaRealTimeDelayBound = 4;
constexpr int kBetaRealTimeCeilingBound = 8;
/// Real time: the windows (of W updates) a decision merges.
constexpr int kBetaRealTimeWindowsMerged = 4;
/// Real time: how many windows kept for a missing or bad summary the source says one by one.
constexpr long long kBetaWarningsSaid = 5;
/// A stopped process's last records: deleting its DDS entities and writing a long run's files.
constexpr Duration kTeardownLimit = seconds(10);
constexpr Duration kWriteFilesLimit = std::chrono::minutes(30);

/// The run's waits, from the command line (--timeout, --ready-timeout, --liveliness,
/// --wait-timeout), and the deadlines derived from them.
struct Timing {
  Duration timeout = seconds(5);         ///< longest wait for any one thing
  Duration ready_timeout = seconds(30);  ///< the start barrier
  Duration liveliness = milliseconds(800);  ///< a peer silent this long is lost
  Duration wait_timeout = seconds(120);  ///< --on-fault wait: the longest pause
  /// An agent without progress republishes its state after this long, then after twice as long as
  /// the time before, up to RepublishCeiling(). kRepublishAfter where a sample can be lost (UDP,
  /// --impair); where none is (data sharing on one host) the republish only says the agent is
  /// alive, and RepublishCeiling() is enough: at 20 ms, 400 waiting agents woke 80 000 receive
  /// threads a second and the run fell to a step a second (grid:20x20, 2026-12-23).
  Duration republish_after = kRepublishAfter;
  /// The source: a start in which no participant matches or becomes READY for this long cannot
  /// succeed by waiting (a process died, or never started) and fails then, naming who is missing,
  /// rather than after the whole ready_timeout. Zero: only ready_timeout ends a start (an explicit
  /// --ready-timeout, for processes a user starts by hand over minutes).
  Duration start_stall = seconds(30);

  /// The longest an agent waits between two republishes: four to a liveliness.
  Duration RepublishCeiling() const { return std::max(republish_after, liveliness / 4); }
  /// A lockstep agent waits this long for one input before it calls the run stalled.
  Duration StallLimit() const { return timeout; }
  /// An agent that finished waits this long for SHUTDOWN: longer than the source waits for the
  /// last FINISHED and the monitor, so the source's verdict comes first. Agents finish apart by up
  /// to the graph's diameter in steps (grid:25x40 on 2 cores: over 10 s between the first and the
  /// last).
  Duration ShutdownLimit() const { return SourceFinishLimit() + MonitorFinishLimit() + liveliness; }
  /// A process following a pause gives the source its --wait-timeout and then the ABORT's way.
  Duration FollowedPauseLimit() const { return wait_timeout + 2 * timeout; }
  /// The source: no progress of the pinned agents this long is a stalled run.
  Duration SourceProgressLimit() const { return 2 * timeout; }
  /// The source: every Zs is out, and some process has not finished after this long.
  Duration SourceFinishLimit() const { return 4 * timeout; }
  /// The source: every agent finished, the monitor not; it is waited for this long.
  Duration MonitorFinishLimit() const { return timeout; }
  /// The monitor: no record at all for this long, the run not complete.
  Duration RecordSilenceLimit() const { return timeout; }

  // The watchdog (node::KeepAlive): how long each stretch of the main thread may take at most.
  Duration BarrierWatch() const { return ready_timeout + timeout; }
  Duration CoordinatorBarrierWatch() const { return 2 * ready_timeout + 2 * timeout; }
  Duration ResumeWatch() const { return 2 * ready_timeout + timeout; }
  Duration FirstWatch() const { return ready_timeout + 2 * timeout; }
  // A saturated machine delays every thread the more the more processes share it: the liveliness
  // (by default 10 ms a participant) says how late a live process may be, and the watchdog allows
  // twice that besides, so it ends hung processes, not starved ones (at grid:25x40, 1003
  // processes on 2 cores, live agents went 15 s without a pass of their loop during the start).
  Duration LoopWatch() const { return 2 * timeout + seconds(5) + 2 * liveliness; }
  /// Deleting the DDS entities: a hub's are matched with every agent.
  Duration TeardownWatch() const { return kTeardownLimit + 2 * liveliness; }
  Duration ClockWatch() const { return 2 * timeout; }
};

/// Seconds, for messages.
inline double SecondsOf(Duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace dsr::protocol
