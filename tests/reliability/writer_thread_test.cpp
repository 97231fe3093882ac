// node::WriterThread: what the real-time clock posts is written on another thread, the newest
// state only or every record batch in order, and nothing pending is lost when it ends. A write
// that blocks (here: held at a gate) never holds up the poster.
#include <gtest/gtest.h>

#include <future>
#include <mutex>
#include <vector>

#include "dsr/node/writer_thread.hpp"

namespace {

using dsr::node::Backlog;
using dsr::node::WriterThread;

// A write callback that records what it writes and holds its first write until Open().
class GatedSink {
 public:
  void Write(int& value) {
    if (first_) {
      first_ = false;
      entered_.set_value();
      gate_.get_future().wait();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    written_.push_back(value);
  }
  void WaitUntilFirstWriteBlocks() { entered_.get_future().wait(); }
  void Open() { gate_.set_value(); }
  std::vector<int> written() {
    std::lock_guard<std::mutex> lock(mutex_);
    return written_;
  }

 private:
  bool first_ = true;  // only the writer thread reads and clears it
  std::promise<void> entered_, gate_;
  std::mutex mutex_;
  std::vector<int> written_;
};

TEST(WriterThread, EveryBatchIsWrittenInOrderWhilePostsGoOnDuringABlockedWrite) {
  GatedSink sink;
  {
    WriterThread<int> writer(Backlog::kEvery, [&](int& v) { sink.Write(v); });
    writer.Post(0);
    sink.WaitUntilFirstWriteBlocks();
    for (int i = 1; i < 1000; ++i) writer.Post(i);  // returns at once: the write is blocked
    sink.Open();
  }  // the destructor writes what is pending
  std::vector<int> expected(1000);
  for (int i = 0; i < 1000; ++i) expected[static_cast<size_t>(i)] = i;
  EXPECT_EQ(sink.written(), expected);
}

TEST(WriterThread, NewestOnlySkipsStatesReplacedWhileAWriteWasBlocked) {
  GatedSink sink;
  {
    WriterThread<int> writer(Backlog::kNewestOnly, [&](int& v) { sink.Write(v); });
    writer.Post(0);
    sink.WaitUntilFirstWriteBlocks();
    for (int i = 1; i < 1000; ++i) writer.Post(i);
    sink.Open();
  }
  EXPECT_EQ(sink.written(), (std::vector<int>{0, 999}));
}

TEST(WriterThread, WhatIsPostedJustBeforeTheEndIsStillWritten) {
  std::vector<int> written;  // read after the writer thread has been joined
  {
    WriterThread<int> writer(Backlog::kEvery, [&](int& v) { written.push_back(v); });
    writer.Post(7);
    writer.Post(8);
  }
  EXPECT_EQ(written, (std::vector<int>{7, 8}));
}

}  // namespace
