// pthread_once for cfgen's executables (cmake/fast_once.cmake, docs/performance.md "Shared maps and SUMO
// throughput", tenth session): glibc 2.36's __pthread_once_slow ends every first run of an initialiser with a
// futex_wake system call, whether or not a thread waits. CGAL's lazy exact numbers (CGAL_HAS_THREADS) evaluate
// each exact value under std::call_once, which is pthread_once, so a SUMO crop's drivable union made about 450
// futex calls per scene (9 % of `cfgen generate`'s CPU time on distinct large-grid crops). This definition in the
// executable takes precedence over libc's for the whole process; it wakes only when a thread actually waits.
//
// States of the once word (only this function reads or writes it): 0 not run, 1 running, 3 running with
// waiters, 2 done. An initialiser that throws (std::call_once's callable; libstdc++ runs it inside pthread_once)
// resets the word to 0, wakes the waiters and rethrows, so that another call runs it (std::call_once's contract).
// Not used under sanitizers, in the libraries or in the Python extension (an extension must not replace libc's
// functions for the interpreter).
#include <linux/futex.h>
#include <pthread.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <climits>

namespace {

static_assert(sizeof(pthread_once_t) == sizeof(int) && alignof(pthread_once_t) >= alignof(int));

constexpr int kNotRun = 0, kRunning = 1, kDone = 2, kRunningWithWaiters = 3;

std::atomic<int>& word(pthread_once_t* once) { return *reinterpret_cast<std::atomic<int>*>(once); }

void wake_all(pthread_once_t* once) { syscall(SYS_futex, once, FUTEX_WAKE_PRIVATE, INT_MAX, nullptr, nullptr, 0); }

/// Sleeps while the word is kRunningWithWaiters (returns at once if it is not, or on a spurious wake-up).
void wait_while_running(pthread_once_t* once) {
  syscall(SYS_futex, once, FUTEX_WAIT_PRIVATE, kRunningWithWaiters, nullptr, nullptr, 0);
}

}  // namespace

extern "C" int pthread_once(pthread_once_t* once, void (*init)(void)) {
  std::atomic<int>& w = word(once);
  if (w.load(std::memory_order_acquire) == kDone) return 0;
  for (;;) {
    int seen = kNotRun;
    if (w.compare_exchange_strong(seen, kRunning, std::memory_order_acquire)) {
      try {
        init();
      } catch (...) {
        if (w.exchange(kNotRun, std::memory_order_acq_rel) == kRunningWithWaiters) wake_all(once);
        throw;
      }
      if (w.exchange(kDone, std::memory_order_acq_rel) == kRunningWithWaiters) wake_all(once);
      return 0;
    }
    if (seen == kDone) return 0;
    // Running in another thread: announce a waiter (unless one did), then sleep until it is done or reset.
    if (seen == kRunning && !w.compare_exchange_strong(seen, kRunningWithWaiters, std::memory_order_acquire) &&
        seen != kRunningWithWaiters)
      continue;  // it finished or was reset meanwhile: look again
    wait_while_running(once);
  }
}
