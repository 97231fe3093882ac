#pragma once
// Writes, on a thread of its own, what a thread that must not wait (the real-time clock) posts.
#include <chrono>
#include <functional>
#include <thread>
#include <utility>
#include <vector>

#include "dsr/sync/mutex.hpp"

namespace dsr::node {

/// What a WriterThread does with samples posted faster than it writes them.
enum class Backlog {
  kNewestOnly,  // a sample replaced before it was written is skipped: a state, where only the newest matters
  kEvery,       // every sample is written, in order: a record batch, which the monitor must get whole
};

/// Hands samples from the clock to a thread that writes them. A DDS write can block (a reliable
/// writer waiting for its reader, a lock held in shared memory); the clock then still keeps
/// time. Construct it before the caller raises its own priority: the thread inherits the
/// scheduling of the thread that makes it.
template <typename Sample>
class WriterThread {
 public:
  WriterThread(Backlog backlog, std::function<void(Sample&)> write)
      : backlog_(backlog), write_(std::move(write)), thread_([this] { Loop(); }) {}
  /// Writes what is still pending, then ends the thread.
  ~WriterThread() {
    {
      sync::MutexLock lock(mutex_);
      stop_ = true;
    }
    changed_.NotifyOne();
    thread_.join();
  }
  WriterThread(const WriterThread&) = delete;
  WriterThread& operator=(const WriterThread&) = delete;

  void Post(const Sample& sample) EXCLUDES(mutex_) {
    {
      sync::MutexLock lock(mutex_);
      if (backlog_ == Backlog::kNewestOnly) pending_.clear();
      pending_.push_back(sample);
    }
    changed_.NotifyOne();
  }

 private:
  void Loop() EXCLUDES(mutex_) {
    constexpr auto kIdleLook = std::chrono::seconds(1);  // every wait has a timeout
    std::vector<Sample> writing;  // swapped with pending_: after the first posts, neither allocates
    sync::MutexLock lock(mutex_);
    while (true) {
      while (!stop_ && pending_.empty()) changed_.WaitUntil(mutex_, std::chrono::steady_clock::now() + kIdleLook);
      if (pending_.empty()) return;  // stopped, nothing left to write
      writing.swap(pending_);
      lock.Unlock();  // the next samples may be posted while these are written
      for (Sample& sample : writing) write_(sample);
      writing.clear();
      lock.Lock();
    }
  }

  const Backlog backlog_;
  sync::Mutex mutex_{true};  // the SCHED_FIFO clock posts: whoever holds it runs at its priority
  sync::CondVar changed_;
  std::vector<Sample> pending_ GUARDED_BY(mutex_);
  bool stop_ GUARDED_BY(mutex_) = false;
  std::function<void(Sample&)> write_;
  std::thread thread_;  // last: it starts with every member above ready
};

}  // namespace dsr::node
