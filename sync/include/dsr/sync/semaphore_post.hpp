#pragma once
// The programs that run Fast DDS replace glibc's sem_post (semaphore_post.cpp) with one that
// enters the kernel only when a waiter may be asleep. Fast DDS 2.9 notifies a data-sharing
// reader of each new sample with a sem_post on a semaphore in shared memory. glibc's sem_post
// calls futex(FUTEX_WAKE) whenever the semaphore counts a registered waiter, and a reader's thread
// woken by its first neighbour's sample stays registered until it runs: its other neighbours'
// posts of that step each enter the kernel and wake nobody. A system call costs about 1 us on the
// project's VM (docs/performance.md).
#include <cstdint>

// 1 where semaphore_post.cpp defines sem_post: glibc 2.21 or later with its 64-bit semaphore word
// (x86-64, AArch64), and no sanitizer, whose own sem_post must see every post.
#if defined(__has_feature)
#if __has_feature(thread_sanitizer) || __has_feature(address_sanitizer)
#define DSR_SYNC_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
#define DSR_SYNC_SANITIZED 1
#endif
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 21)) && \
    (defined(__x86_64__) || defined(__aarch64__)) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__ && \
    !defined(DSR_SYNC_SANITIZED)
#define DSR_SYNC_REPLACES_SEM_POST 1
#else
#define DSR_SYNC_REPLACES_SEM_POST 0
#endif

namespace dsr::sync {

/// Whether a sem_post that found glibc's 64-bit semaphore word `before` (the value in its low 32
/// bits, the registered waiters in its high 32; glibc's nptl/internaltypes.h) must wake a waiter.
/// A waiter sleeps in the kernel only while the value is 0, and glibc registers it before it
/// sleeps. With as many tokens posted and not yet taken as registered waiters, every sleeper has
/// been sent its wake-up already: the sleepers are never more than the wake-ups under way plus the
/// registered waiters the tokens do not cover (the proof, transition by transition, in
/// docs/design.md "The notification's system calls").
constexpr bool PostMustWake(std::uint64_t before) {
  const auto waiters = static_cast<std::uint32_t>(before >> 32);
  const auto value = static_cast<std::uint32_t>(before);
  return waiters > value;
}

/// True when this program's sem_post is semaphore_post.cpp's: DSR_SYNC_REPLACES_SEM_POST, and
/// glibc's semaphore layout as expected when the program started. False: every sem_post is glibc's.
bool SemaphorePostReplaced();

}  // namespace dsr::sync
