#pragma once
// The project's one mutex and condition variable, annotated for Clang's thread-safety analysis
// (annotations.hpp): every piece of state shared between threads names the Mutex that guards it,
// and a build with -Werror=thread-safety refuses code that touches it without. POSIX underneath,
// so ThreadSanitizer sees every lock.
#include <pthread.h>

#include <chrono>

#include "dsr/sync/annotations.hpp"

namespace dsr::sync {

using SteadyTime = std::chrono::steady_clock::time_point;

class CAPABILITY("mutex") Mutex {
 public:
  /// With `priority_inheritance`, a thread holding it runs at the priority of the highest waiting
  /// for it: a real-time clock thread (SCHED_FIFO) shares state with DDS receive threads of normal
  /// priority, and one of those preempted while holding the lock would make the clock late.
  /// Contended, such a mutex always goes through the kernel (lockstep lost a quarter of its rate
  /// on grid:5x5 with it), so only where a clock thread exists.
  explicit Mutex(bool priority_inheritance = false);
  ~Mutex();
  Mutex(const Mutex&) = delete;
  Mutex& operator=(const Mutex&) = delete;

  void Lock() ACQUIRE();
  void Unlock() RELEASE();
  bool TryLock() TRY_ACQUIRE(true);

 private:
  friend class CondVar;
  pthread_mutex_t mutex_;
};

/// Holds a Mutex for its scope. Unlock() lets it go early (a loop that works on what it took
/// without the lock), Lock() takes it again; the destructor releases it only if held.
class SCOPED_CAPABILITY MutexLock {
 public:
  explicit MutexLock(Mutex& mutex) ACQUIRE(mutex) : mutex_(mutex) { mutex_.Lock(); }
  ~MutexLock() RELEASE() {
    if (held_) mutex_.Unlock();
  }
  MutexLock(const MutexLock&) = delete;
  MutexLock& operator=(const MutexLock&) = delete;

  void Unlock() RELEASE() {
    held_ = false;
    mutex_.Unlock();
  }
  void Lock() ACQUIRE() {
    mutex_.Lock();
    held_ = true;
  }

 private:
  Mutex& mutex_;
  bool held_ = true;
};

/// A condition variable on the steady clock.
class CondVar {
 public:
  CondVar();
  ~CondVar();
  CondVar(const CondVar&) = delete;
  CondVar& operator=(const CondVar&) = delete;

  /// Releases `mutex` while waiting, holds it again on return; returns false at `deadline`.
  /// May wake early: the caller looks at its state again.
  bool WaitUntil(Mutex& mutex, SteadyTime deadline) REQUIRES(mutex);
  void NotifyAll();
  void NotifyOne();

 private:
  pthread_cond_t cond_;
};

}  // namespace dsr::sync
