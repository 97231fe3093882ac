// The sem_post of the programs that run Fast DDS (dsr/sync/semaphore_post.hpp): when it wakes,
// that it is the one the program's libraries call, glibc's layout it relies on, and that no post
// is lost with waiters that sleep, time out and come back, in one process or shared.
#include <dlfcn.h>
#include <semaphore.h>

#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <chrono>
#include <cstdint>
#include <ctime>
#include <random>
#include <thread>
#include <vector>

#include "dsr/sync/semaphore_post.hpp"

namespace {

using dsr::sync::PostMustWake;

constexpr std::uint64_t Word(std::uint32_t waiters, std::uint32_t value) {
  return (static_cast<std::uint64_t>(waiters) << 32) | value;
}

std::uint64_t WordOf(sem_t& s) { return __atomic_load_n(reinterpret_cast<std::uint64_t*>(&s), __ATOMIC_ACQUIRE); }

timespec RealtimeIn(std::chrono::milliseconds from_now) {
  timespec t{};
  clock_gettime(CLOCK_REALTIME, &t);
  const long long ns = t.tv_nsec + std::chrono::nanoseconds(from_now).count();
  t.tv_sec += static_cast<time_t>(ns / 1000000000);
  t.tv_nsec = static_cast<long>(ns % 1000000000);
  return t;
}

TEST(SemaphorePost, WakesOnlyWhileAWaiterLacksAToken) {
  EXPECT_FALSE(PostMustWake(Word(0, 0)));  // nobody waits
  EXPECT_FALSE(PostMustWake(Word(0, 7)));
  EXPECT_TRUE(PostMustWake(Word(1, 0)));   // a waiter may sleep: glibc's case
  EXPECT_FALSE(PostMustWake(Word(1, 1)));  // its wake-up is sent: the posts after the first of a step
  EXPECT_TRUE(PostMustWake(Word(2, 1)));   // one woken, the other may sleep
  EXPECT_FALSE(PostMustWake(Word(2, 2)));
  EXPECT_TRUE(PostMustWake(Word(5, 4)));
  EXPECT_TRUE(PostMustWake(Word(0xffffffffu, 0xfffffffeu)));
}

TEST(SemaphorePost, IsTheOneTheProgramsLibrariesCall) {
#if !DSR_SYNC_REPLACES_SEM_POST
  EXPECT_FALSE(dsr::sync::SemaphorePostReplaced()) << "a sanitizer's sem_post must see every post";
#else
  ASSERT_TRUE(dsr::sync::SemaphorePostReplaced());
  // What a library's call resolves to: the program's definition, exported, before glibc's.
  void* const global = dlsym(RTLD_DEFAULT, "sem_post");
  void* const glibc = dlsym(RTLD_NEXT, "sem_post");
  EXPECT_EQ(global, reinterpret_cast<void*>(&sem_post));
  EXPECT_NE(global, glibc);
#endif
}

// glibc's word as the replacement reads it: a thread blocked in sem_wait counts in the high 32
// bits, the tokens in the low 32.
TEST(SemaphorePost, GlibcCountsABlockedWaiterInTheHighWord) {
  sem_t s;
  ASSERT_EQ(sem_init(&s, 1, 0), 0);
  std::atomic<int> got{-1};
  std::thread waiter([&] {
    const timespec deadline = RealtimeIn(std::chrono::seconds(10));
    got = sem_timedwait(&s, &deadline);
  });
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (WordOf(s) != Word(1, 0) && std::chrono::steady_clock::now() < give_up) std::this_thread::yield();
  EXPECT_EQ(WordOf(s), Word(1, 0));
  ASSERT_EQ(sem_post(&s), 0);  // wakes it
  ASSERT_EQ(sem_post(&s), 0);  // a token for later, whether or not it has run
  waiter.join();
  EXPECT_EQ(got.load(), 0);
  EXPECT_EQ(WordOf(s), Word(0, 1));
  EXPECT_EQ(sem_trywait(&s), 0);
  EXPECT_EQ(WordOf(s), Word(0, 0));
  sem_destroy(&s);
}

TEST(SemaphorePost, OverflowIsRefusedAsGlibcDoes) {
  sem_t s;
  ASSERT_EQ(sem_init(&s, 0, SEM_VALUE_MAX), 0);
  errno = 0;
  EXPECT_EQ(sem_post(&s), -1);
  EXPECT_EQ(errno, EOVERFLOW);
  sem_destroy(&s);
}

// Posters in bursts, waiters that sleep; with `short_waits`, waiters that also time out every
// millisecond and wait again. Every token is taken, and no waiter waits out its long deadline
// while tokens are there: a lost wake-up would leave one asleep for 10 s.
void ExpectNoLostWakeUp(int pshared, bool short_waits) {
  constexpr int kWaiters = 4, kPosters = 2, kPerPoster = 50000;
  sem_t s;
  ASSERT_EQ(sem_init(&s, pshared, 0), 0);
  std::atomic<int> taken{0}, lost{0};
  std::vector<std::thread> threads;
  for (int w = 0; w < kWaiters; ++w)
    threads.emplace_back([&] {
      while (taken.load() < kPosters * kPerPoster) {
        const timespec deadline = RealtimeIn(short_waits ? std::chrono::milliseconds(1) : std::chrono::seconds(10));
        if (sem_timedwait(&s, &deadline) == 0) {
          ++taken;
        } else if (errno == ETIMEDOUT && !short_waits) {
          ++lost;
          return;
        }
      }
    });
  for (int p = 0; p < kPosters; ++p)
    threads.emplace_back([&, p] {
      std::mt19937 random(static_cast<unsigned>(17 + p));
      for (int i = 0; i < kPerPoster;) {
        const int burst = std::min(1 + static_cast<int>(random() % 4), kPerPoster - i);
        for (int b = 0; b < burst; ++b) ASSERT_EQ(sem_post(&s), 0);
        i += burst;
        if (random() % 8 == 0) std::this_thread::yield();
      }
    });
  // The waiters end when all tokens are taken; those still waiting then need a post each.
  for (int p = kWaiters; p < kWaiters + kPosters; ++p) threads[static_cast<size_t>(p)].join();
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (taken.load() < kPosters * kPerPoster && lost.load() == 0 && std::chrono::steady_clock::now() < give_up)
    std::this_thread::yield();
  for (int w = 0; w < kWaiters; ++w) sem_post(&s);
  for (int w = 0; w < kWaiters; ++w) threads[static_cast<size_t>(w)].join();
  EXPECT_EQ(lost.load(), 0) << "a waiter slept through its deadline with tokens posted";
  EXPECT_GE(taken.load(), kPosters * kPerPoster);
  sem_destroy(&s);
}

TEST(SemaphorePost, NoWakeUpLostInOneProcess) { ExpectNoLostWakeUp(0, false); }
TEST(SemaphorePost, NoWakeUpLostShared) { ExpectNoLostWakeUp(1, false); }
TEST(SemaphorePost, NoWakeUpLostWithWaitersTimingOut) { ExpectNoLostWakeUp(1, true); }

}  // namespace
