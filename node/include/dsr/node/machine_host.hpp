#pragma once
// The one shell of the three roles: a protocol machine in a process whose DDS threads, main
// thread and (in real time) clock thread all feed it events. The host owns the lock, the hand-off
// of samples from receive threads, applying the machine's effects and the main thread's wait; a
// role (agent/, source/, monitor/) only wires its endpoints and says what its effects mean.
//
// What a role gives the host, as `Effects` (owned by the host, touched only under its lock):
//   void Apply(Outbox& out);                 after every event: what must keep its order with the
//                                            events (samples out), removed from `out`
//   void SetAside(Outbox& out, Outbox& aside);  at the main thread's look: what it applies with
//                                            the lock released (writes that wait for DDS threads)
//   void Feed(Machine& m, Time now, const Mail& mail);  with Post: one sample to the machine
// The machine gives `outbox()` (with a `wake` flag: the main thread should look now).
#include <chrono>
#include <cstdint>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

#include "dsr/dds/participant.hpp"
#include "dsr/node/watchdog.hpp"
#include "dsr/sync/mutex.hpp"

namespace dsr::node {

/// For a host whose role posts no samples.
struct NoMail {};

/// What the main thread's look says: the exit status once the run is over, else how long it may
/// wait for a wake-up before it looks again.
struct NextLook {
  std::optional<int> status;
  std::chrono::milliseconds within{0};

  static NextLook Done(int status) { return {status, {}}; }
  static NextLook Within(std::chrono::milliseconds within) { return {std::nullopt, within}; }
};

template <typename Machine, typename Effects, typename Mail = NoMail>
class MachineHost {
 public:
  using Outbox = std::decay_t<decltype(std::declval<Machine&>().outbox())>;
  using Time = std::chrono::steady_clock::time_point;

  /// `priority_inheritance` where a real-time clock thread shares the machine (sync::Mutex);
  /// `signal` wakes the main thread.
  MachineHost(Machine machine, Effects effects, bool priority_inheritance, dds::Signal& signal)
      : signal_(signal), mutex_(priority_inheritance), machine_(std::move(machine)), effects_(std::move(effects)) {}
  MachineHost(const MachineHost&) = delete;
  MachineHost& operator=(const MachineHost&) = delete;

  /// Any thread: `event(machine, effects)` under the lock, then what the machine asked applied
  /// (and the main thread woken if it asked). Returns what `event` returns.
  template <typename Event>
  auto Locked(Event&& event) EXCLUDES(mutex_) {
    sync::MutexLock lock(mutex_);
    if constexpr (std::is_void_v<decltype(event(machine_, effects_))>) {
      event(machine_, effects_);
      Drain();
    } else {
      auto result = event(machine_, effects_);
      Drain();
      return result;
    }
  }

  /// A receive thread's sample. Delivered at once, unless another receive thread is delivering:
  /// then left in the mail, which that thread delivers before it lets go of the lock. Sleeping
  /// on the lock instead cost a futex wait and a wake-up per sample (perf: 12% of an agent's
  /// samples in lock waits while another thread wrote its state). Held by any other thread (the
  /// main thread, the clock), the lock is waited for, since those threads do not deliver.
  void Post(Mail mail) EXCLUDES(mutex_, mail_mutex_) {
    {
      sync::MutexLock lock(mail_mutex_);
      mail_.push_back(std::move(mail));
    }
    DeliverMail();
  }

  /// The main thread's look: `event` under the lock, then everything the machine left for the
  /// main thread, to apply with the lock released.
  template <typename Event>
  Outbox Take(Event&& event) EXCLUDES(mutex_) {
    Outbox aside;
    sync::MutexLock lock(mutex_);
    event(machine_, effects_);
    Drain();
    effects_.SetAside(machine_.outbox(), aside);
    return aside;
  }

  /// Take, and then, under the same lock and after the setting aside, `after(machine)`: what the
  /// main thread reads of the machine once its look is done (one lock per look, not two).
  template <typename Event, typename After>
  std::pair<Outbox, std::invoke_result_t<After, const Machine&>> Take(Event&& event, After&& after)
      EXCLUDES(mutex_) {
    Outbox aside;
    sync::MutexLock lock(mutex_);
    event(machine_, effects_);
    Drain();
    effects_.SetAside(machine_.outbox(), aside);
    return {std::move(aside), after(std::as_const(machine_))};
  }

  /// The main thread's loop: `look()` until it returns a status, waiting between looks for a
  /// wake-up or its `within`. The notification count is read before each look, so a wake-up
  /// that comes while it looks ends the next wait at once. A stop signal is such a wake-up
  /// (WakeOnStopSignal): the looks need not come often for it.
  template <typename Look>
  int Loop(Look&& look) {
    const StopSignalWake wake([this] { signal_.Notify(); });
    while (true) {
      const std::uint64_t seen = signal_.generation();
      const NextLook next = look();
      if (next.status) return *next.status;
      if (next.within.count() > 0) signal_.WaitPast(seen, next.within);
    }
  }

  dds::Signal& signal() { return signal_; }

 private:
  void Drain() REQUIRES(mutex_) {
    Outbox& out = machine_.outbox();
    const bool wake = std::exchange(out.wake, false);
    effects_.Apply(out);
    if (wake) signal_.Notify();  // the main thread's wait takes none of our locks
  }

  void DeliverMail() EXCLUDES(mutex_, mail_mutex_) {
    while (true) {
      if (!mutex_.TryLock()) {
        {
          sync::MutexLock lock(mail_mutex_);
          if (delivering_) return;  // the holder looks at the mail before it lets go
        }
        mutex_.Lock();
      }
      {
        sync::MutexLock lock(mail_mutex_);
        delivering_ = true;
        taken_.swap(mail_);
      }
      const Time now = std::chrono::steady_clock::now();
      for (const Mail& m : taken_) {  // in arrival order: one topic's samples stay in order
        effects_.Feed(machine_, now, m);
        Drain();  // a step's state goes out at once
      }
      taken_.clear();
      {
        sync::MutexLock lock(mail_mutex_);
        delivering_ = false;
      }
      mutex_.Unlock();
      sync::MutexLock lock(mail_mutex_);
      if (mail_.empty()) return;
    }
  }

  dds::Signal& signal_;
  sync::Mutex mutex_;  // the machine, its effects and the mail being delivered
  Machine machine_ GUARDED_BY(mutex_);
  Effects effects_ GUARDED_BY(mutex_);
  std::vector<Mail> taken_ GUARDED_BY(mutex_);  // the mail being delivered (its capacity kept)
  sync::Mutex mail_mutex_;
  std::vector<Mail> mail_ GUARDED_BY(mail_mutex_);
  bool delivering_ GUARDED_BY(mail_mutex_) = false;  // a receive thread holds mutex_ and reads the mail
};

/// The newest of a value a DDS thread notes without the host's lock (which the stepping threads
/// hold), taken by the main thread at its next look.
template <typename T>
class Noted {
 public:
  void Note(T value) EXCLUDES(mutex_) {
    sync::MutexLock lock(mutex_);
    value_ = std::move(value);
  }
  std::optional<T> Take() EXCLUDES(mutex_) {
    sync::MutexLock lock(mutex_);
    return std::exchange(value_, std::nullopt);
  }

 private:
  sync::Mutex mutex_;
  std::optional<T> value_ GUARDED_BY(mutex_);
};

}  // namespace dsr::node
