#include "dsr/sync/mutex.hpp"

#include <cerrno>
#include <ctime>
#include <system_error>

namespace dsr::sync {

Mutex::Mutex(bool priority_inheritance) {
  pthread_mutexattr_t attributes;
  pthread_mutexattr_init(&attributes);
  pthread_mutexattr_setprotocol(&attributes, priority_inheritance ? PTHREAD_PRIO_INHERIT : PTHREAD_PRIO_NONE);
  pthread_mutex_init(&mutex_, &attributes);
  pthread_mutexattr_destroy(&attributes);
}

Mutex::~Mutex() { pthread_mutex_destroy(&mutex_); }

void Mutex::Lock() {
  const int error = pthread_mutex_lock(&mutex_);
  if (error != 0) throw std::system_error(error, std::generic_category(), "pthread_mutex_lock");
}

void Mutex::Unlock() { pthread_mutex_unlock(&mutex_); }

bool Mutex::TryLock() { return pthread_mutex_trylock(&mutex_) == 0; }

CondVar::CondVar() {
  pthread_condattr_t attributes;
  pthread_condattr_init(&attributes);
  pthread_condattr_setclock(&attributes, CLOCK_MONOTONIC);  // std::chrono::steady_clock's
  pthread_cond_init(&cond_, &attributes);
  pthread_condattr_destroy(&attributes);
}

CondVar::~CondVar() { pthread_cond_destroy(&cond_); }

bool CondVar::WaitUntil(Mutex& mutex, SteadyTime deadline) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline.time_since_epoch()).count();
  timespec when{};
  when.tv_sec = static_cast<time_t>(ns / 1000000000);
  when.tv_nsec = static_cast<long>(ns % 1000000000);
  return pthread_cond_timedwait(&cond_, &mutex.mutex_, &when) != ETIMEDOUT;
}

void CondVar::NotifyAll() { pthread_cond_broadcast(&cond_); }

void CondVar::NotifyOne() { pthread_cond_signal(&cond_); }

}  // namespace dsr::sync
