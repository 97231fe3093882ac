// dsr::sync: the annotated mutex, its scoped lock (released early and taken again) and the
// condition variable, whose every wait has a deadline.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "dsr/sync/mutex.hpp"

namespace {

using dsr::sync::CondVar;
using dsr::sync::Mutex;
using dsr::sync::MutexLock;
using std::chrono::milliseconds;
using std::chrono::steady_clock;

struct Counter {
  Mutex mutex;
  CondVar changed;
  int value GUARDED_BY(mutex) = 0;
};

// Whether another thread can take `mutex` now (and lets it go at once).
bool TakenByAnotherThread(Mutex& mutex) {
  bool taken = false;
  std::thread([&] {
    if (mutex.TryLock()) {
      taken = true;
      mutex.Unlock();
    }
  }).join();
  return taken;
}

TEST(SyncMutex, TryLockFailsWhileAnotherThreadHoldsIt) {
  for (bool inherit : {false, true}) {
    Mutex mutex(inherit);
    mutex.Lock();
    const bool taken = TakenByAnotherThread(mutex);
    EXPECT_FALSE(taken) << "priority inheritance " << inherit;
    mutex.Unlock();
    if (mutex.TryLock())
      mutex.Unlock();
    else
      ADD_FAILURE() << "not free again";
  }
}

TEST(SyncMutex, TwoThreadsCountUnderTheLock) {
  Counter c;
  auto add = [&] {
    for (int i = 0; i < 10000; ++i) {
      MutexLock lock(c.mutex);
      ++c.value;
    }
  };
  std::thread other(add);
  add();
  other.join();
  MutexLock lock(c.mutex);
  EXPECT_EQ(c.value, 20000);
}

TEST(SyncMutexLock, UnlockLetsAnotherThreadInAndLockTakesItBack) {
  Mutex mutex;
  MutexLock lock(mutex);
  lock.Unlock();
  bool taken = TakenByAnotherThread(mutex);
  EXPECT_TRUE(taken);
  lock.Lock();
  taken = TakenByAnotherThread(mutex);
  EXPECT_FALSE(taken);
}

TEST(SyncMutexLock, ReleasedEarlyItDoesNotUnlockAgainAtTheEnd) {
  Mutex mutex;
  {
    MutexLock lock(mutex);
    lock.Unlock();
  }
  // Unlocked once only: another thread can take it and this one can too, afterwards.
  bool taken = TakenByAnotherThread(mutex);
  EXPECT_TRUE(taken);
  if (mutex.TryLock())
    mutex.Unlock();
  else
    ADD_FAILURE() << "unlocked twice or never";
}

TEST(SyncCondVar, WaitUntilReturnsFalseAtItsDeadline) {
  Counter c;
  MutexLock lock(c.mutex);
  const auto start = steady_clock::now();
  bool woken = true;
  while (woken && steady_clock::now() < start + milliseconds(50))
    woken = c.changed.WaitUntil(c.mutex, start + milliseconds(50));  // a spurious wake-up loops
  EXPECT_FALSE(woken);
  EXPECT_GE(steady_clock::now() - start, milliseconds(50));
}

TEST(SyncCondVar, NotifyWakesAWaiterThatSeesTheNewState) {
  for (bool all : {false, true}) {
    Counter c;
    std::thread notifier([&] {
      {
        MutexLock lock(c.mutex);
        c.value = 1;
      }
      if (all)
        c.changed.NotifyAll();
      else
        c.changed.NotifyOne();
    });
    {
      MutexLock lock(c.mutex);
      const auto deadline = steady_clock::now() + std::chrono::seconds(10);
      while (c.value == 0 && c.changed.WaitUntil(c.mutex, deadline)) {
      }
      EXPECT_EQ(c.value, 1);
    }
    notifier.join();
  }
}

}  // namespace
