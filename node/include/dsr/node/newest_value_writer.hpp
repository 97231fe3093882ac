#pragma once
// Writes, on a thread of its own, the newest of the values handed to it.
#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

#include "dsr/node/common.hpp"

namespace dsr::node {

/// Hands a value from a thread that must not wait (the real-time clock) to one that writes it.
/// A value replaced before it was written is skipped: only the newest state matters to a
/// listener. Construct it before the caller raises its own priority: the thread inherits the
/// scheduling of the thread that makes it.
template <typename Sample>
class NewestValueWriter {
 public:
  explicit NewestValueWriter(std::function<void(Sample&)> write)
      : write_(std::move(write)), thread_([this] { Loop(); }) {}
  /// Writes the value still pending, then ends the thread.
  ~NewestValueWriter() {
    {
      std::lock_guard<PiMutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_one();
    thread_.join();
  }
  NewestValueWriter(const NewestValueWriter&) = delete;
  NewestValueWriter& operator=(const NewestValueWriter&) = delete;

  void Post(const Sample& sample) {
    {
      std::lock_guard<PiMutex> lock(mutex_);
      pending_ = sample;
    }
    changed_.notify_one();
  }

 private:
  void Loop() {
    std::unique_lock<PiMutex> lock(mutex_);
    while (true) {
      changed_.wait(lock, [&] { return stop_ || pending_.has_value(); });
      if (!pending_) return;  // stopped, nothing left to write
      Sample sample = std::move(*pending_);
      pending_.reset();
      lock.unlock();  // the next value may be posted while this one is written
      write_(sample);
      lock.lock();
    }
  }

  PiMutex mutex_{true};  // the SCHED_FIFO clock posts: whoever holds it runs at its priority
  std::condition_variable_any changed_;
  std::optional<Sample> pending_;
  bool stop_ = false;
  std::function<void(Sample&)> write_;
  std::thread thread_;  // last: it starts with every member above ready
};

}  // namespace dsr::node
