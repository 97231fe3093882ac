// sem_post for the programs that run Fast DDS (dsr/sync/semaphore_post.hpp says why): glibc's,
// except that it enters the kernel only when PostMustWake. Linked into each such program as an
// object, so that it comes before glibc's in the symbol lookup of every library the program loads
// (Fast DDS's included). Where glibc's layout is not the one expected, every call goes to glibc's.
#include "dsr/sync/semaphore_post.hpp"

#include <dlfcn.h>
#include <linux/futex.h>
#include <semaphore.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdint>

namespace dsr::sync {

#if !DSR_SYNC_REPLACES_SEM_POST

bool SemaphorePostReplaced() { return false; }

#else

namespace {

// glibc's struct new_sem (nptl/internaltypes.h).
struct GlibcSemaphore {
  std::uint64_t data;  // the value in the low 32 bits, the registered waiters in the high 32
  int private_flag;    // glibc's "private": 0 for a semaphore of one process, FUTEX_PRIVATE_FLAG shared
  int pad;
};
static_assert(sizeof(GlibcSemaphore) <= sizeof(sem_t), "glibc's semaphore is larger than sem_t");

using Post = int (*)(sem_t*);

Post glibc_post = nullptr;
bool replaced = false;

Post GlibcPost() {
  if (glibc_post == nullptr) glibc_post = reinterpret_cast<Post>(dlsym(RTLD_NEXT, "sem_post"));
  return glibc_post;
}

std::uint64_t DataOf(sem_t* semaphore) {
  return __atomic_load_n(&reinterpret_cast<GlibcSemaphore*>(semaphore)->data, __ATOMIC_RELAXED);
}

int PrivateOf(sem_t* semaphore) { return reinterpret_cast<GlibcSemaphore*>(semaphore)->private_flag; }

// The layout, read through glibc's own calls: the value and the sharing where expected.
bool LayoutAsExpected(Post post) {
  sem_t local, shared;
  if (sem_init(&local, 0, 3) != 0 || sem_init(&shared, 1, 0) != 0) return false;
  bool ok = DataOf(&local) == 3 && PrivateOf(&local) == 0 && PrivateOf(&shared) == FUTEX_PRIVATE_FLAG;
  ok = ok && post(&shared) == 0 && DataOf(&shared) == 1 && sem_trywait(&shared) == 0 && DataOf(&shared) == 0;
  sem_destroy(&local);
  sem_destroy(&shared);
  return ok;
}

// Before main, one thread: whether sem_post is this file's from here on.
__attribute__((constructor)) void ChooseSemaphorePost() {
  const Post post = GlibcPost();
  replaced = post != nullptr && LayoutAsExpected(post);
}

}  // namespace

bool SemaphorePostReplaced() { return replaced; }

#endif

}  // namespace dsr::sync

#if DSR_SYNC_REPLACES_SEM_POST

// glibc 2.36's sem_post (nptl/sem_post.c, 64-bit atomics), but for its condition to wake.
extern "C" int sem_post(sem_t* semaphore) noexcept {
  using namespace dsr::sync;
  if (!replaced) return GlibcPost()(semaphore);  // before the check, or a layout not known
  auto* s = reinterpret_cast<GlibcSemaphore*>(semaphore);
  std::uint64_t d = __atomic_load_n(&s->data, __ATOMIC_RELAXED);
  do {
    if (static_cast<std::uint32_t>(d) == static_cast<std::uint32_t>(SEM_VALUE_MAX)) {
      errno = EOVERFLOW;
      return -1;
    }
  } while (!__atomic_compare_exchange_n(&s->data, &d, d + 1, true, __ATOMIC_RELEASE, __ATOMIC_RELAXED));
  if (PostMustWake(d))  // glibc: any registered waiter; the futex operation as glibc's
    syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&s->data), (FUTEX_WAKE | FUTEX_PRIVATE_FLAG) ^ s->private_flag,
            1, nullptr, nullptr, 0);
  return 0;
}

#endif
