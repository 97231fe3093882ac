// Built into every program and test of a -DDSR_SANITIZE=thread build, nothing else.
//
// Clang 14's ThreadSanitizer intercepts pthread_mutex_timedlock but not pthread_mutex_clocklock,
// which glibc 2.34+ gives std::timed_mutex::try_lock_until on the steady clock; Fast DDS 2.9
// (libfastrtps, uninstrumented) takes its TimedMutex so. TSan then never sees that lock taken,
// reports its unlock as "unlock of an unlocked mutex" and misses the order it gives. Defined in
// the executable, this one comes first for libfastrtps too, and hands the lock to the
// intercepted pthread_mutex_timedlock with the same deadline on CLOCK_REALTIME.
#include <pthread.h>
#include <time.h>

namespace {

constexpr long long kNsPerS = 1000000000LL;

long long Ns(const timespec& t) { return static_cast<long long>(t.tv_sec) * kNsPerS + t.tv_nsec; }

}  // namespace

extern "C" int pthread_mutex_clocklock(pthread_mutex_t* mutex, clockid_t clock, const timespec* deadline) noexcept {
  if (clock == CLOCK_REALTIME) return pthread_mutex_timedlock(mutex, deadline);
  timespec now{}, real_now{};
  clock_gettime(clock, &now);
  clock_gettime(CLOCK_REALTIME, &real_now);
  long long left = Ns(*deadline) - Ns(now);
  if (left < 0) left = 0;
  const long long real = Ns(real_now) + left;
  timespec real_deadline{};
  real_deadline.tv_sec = static_cast<time_t>(real / kNsPerS);
  real_deadline.tv_nsec = static_cast<long>(real % kNsPerS);
  return pthread_mutex_timedlock(mutex, &real_deadline);
}
