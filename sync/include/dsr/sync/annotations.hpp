#pragma once
// Clang's thread-safety annotations (-Wthread-safety): the compiler checks that what a mutex
// guards is touched only with it held. Empty for other compilers. See
// https://clang.llvm.org/docs/ThreadSafetyAnalysis.html for what each one means.

#if defined(__clang__)
#define DSR_THREAD_ANNOTATION(x) __attribute__((x))
#else
#define DSR_THREAD_ANNOTATION(x)
#endif

#define CAPABILITY(name) DSR_THREAD_ANNOTATION(capability(name))
#define SCOPED_CAPABILITY DSR_THREAD_ANNOTATION(scoped_lockable)
#define GUARDED_BY(mutex) DSR_THREAD_ANNOTATION(guarded_by(mutex))
#define PT_GUARDED_BY(mutex) DSR_THREAD_ANNOTATION(pt_guarded_by(mutex))
#define REQUIRES(...) DSR_THREAD_ANNOTATION(requires_capability(__VA_ARGS__))
#define ACQUIRE(...) DSR_THREAD_ANNOTATION(acquire_capability(__VA_ARGS__))
#define RELEASE(...) DSR_THREAD_ANNOTATION(release_capability(__VA_ARGS__))
#define TRY_ACQUIRE(...) DSR_THREAD_ANNOTATION(try_acquire_capability(__VA_ARGS__))
#define EXCLUDES(...) DSR_THREAD_ANNOTATION(locks_excluded(__VA_ARGS__))
#define RETURN_CAPABILITY(x) DSR_THREAD_ANNOTATION(lock_returned(x))
#define NO_THREAD_SAFETY_ANALYSIS DSR_THREAD_ANNOTATION(no_thread_safety_analysis)
