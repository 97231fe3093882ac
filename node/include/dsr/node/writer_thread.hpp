#pragma once
// Writes, on a thread of its own, what a thread that must not wait (the real-time clock) posts.
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "dsr/node/common.hpp"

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
      std::lock_guard<PiMutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_one();
    thread_.join();
  }
  WriterThread(const WriterThread&) = delete;
  WriterThread& operator=(const WriterThread&) = delete;

  void Post(const Sample& sample) {
    {
      std::lock_guard<PiMutex> lock(mutex_);
      if (backlog_ == Backlog::kNewestOnly) pending_.clear();
      pending_.push_back(sample);
    }
    changed_.notify_one();
  }

 private:
  void Loop() {
    std::vector<Sample> writing;  // swapped with pending_: after the first posts, neither allocates
    std::unique_lock<PiMutex> lock(mutex_);
    while (true) {
      changed_.wait(lock, [&] { return stop_ || !pending_.empty(); });
      if (pending_.empty()) return;  // stopped, nothing left to write
      writing.swap(pending_);
      lock.unlock();  // the next samples may be posted while these are written
      for (Sample& sample : writing) write_(sample);
      writing.clear();
      lock.lock();
    }
  }

  const Backlog backlog_;
  PiMutex mutex_{true};  // the SCHED_FIFO clock posts: whoever holds it runs at its priority
  std::condition_variable_any changed_;
  std::vector<Sample> pending_;
  bool stop_ = false;
  std::function<void(Sample&)> write_;
  std::thread thread_;  // last: it starts with every member above ready
};

}  // namespace dsr::node
