// cli/runtime/fast_once.cpp, the executables' pthread_once (cmake/fast_once.cmake): std::call_once's contract
// through it, and that this binary uses it (only it marks a waited-for run with state 3).
#include <gtest/gtest.h>
#include <pthread.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace {

std::atomic<int> g_runs{0};
std::atomic<bool> g_effect{false};
void counted_init() {
  g_runs.fetch_add(1);
  std::this_thread::sleep_for(std::chrono::microseconds(200));
  g_effect.store(true, std::memory_order_relaxed);  // published by pthread_once's own ordering
}

TEST(FastOnce, ManyThreadsRunTheInitialiserOnceAndSeeItsEffect) {
  for (int round = 0; round < 100; ++round) {
    pthread_once_t once = PTHREAD_ONCE_INIT;
    g_runs = 0;
    g_effect = false;
    std::atomic<int> ready{0}, saw_effect{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < 8; ++t)
      threads.emplace_back([&] {
        ready.fetch_add(1);
        while (ready.load() < 8) std::this_thread::yield();
        ASSERT_EQ(pthread_once(&once, counted_init), 0);
        if (g_effect.load(std::memory_order_relaxed)) saw_effect.fetch_add(1);
      });
    for (auto& t : threads) t.join();
    ASSERT_EQ(g_runs.load(), 1) << "round " << round;
    ASSERT_EQ(saw_effect.load(), 8) << "round " << round;
    EXPECT_EQ(pthread_once(&once, counted_init), 0);
    EXPECT_EQ(g_runs.load(), 1);
  }
}

// The initialiser holds until a second caller waits; only the replacement records that (state 3), so this also
// proves that the binary's pthread_once is the replacement. The waiter must then wake when the run ends.
pthread_once_t g_marked = PTHREAD_ONCE_INIT;
std::atomic<bool> g_started{false}, g_saw_waiter{false};
void init_until_waited_for() {
  g_started = true;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    if (reinterpret_cast<std::atomic<int>*>(&g_marked)->load() == 3) {
      g_saw_waiter = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
}

TEST(FastOnce, AWaitingCallerIsMarkedAndWokenWhenTheRunEnds) {
  std::thread runner([] { pthread_once(&g_marked, init_until_waited_for); });
  while (!g_started) std::this_thread::yield();
  std::atomic<bool> waiter_returned{false};
  std::thread waiter([&] {
    pthread_once(&g_marked, init_until_waited_for);
    waiter_returned = true;
  });
  runner.join();
  waiter.join();
  EXPECT_TRUE(g_saw_waiter) << "the waiter was not recorded: glibc's pthread_once is in use, not the replacement";
  EXPECT_TRUE(waiter_returned);
  EXPECT_EQ(reinterpret_cast<std::atomic<int>*>(&g_marked)->load(), 2);
}

TEST(FastOnce, AThrowingCallableLeavesTheFlagForTheNextCall) {
  std::once_flag flag;
  int calls = 0;
  EXPECT_THROW(std::call_once(flag, [&] { ++calls; throw std::runtime_error("first"); }), std::runtime_error);
  EXPECT_THROW(std::call_once(flag, [&] { ++calls; throw std::runtime_error("second"); }), std::runtime_error);
  std::call_once(flag, [&] { ++calls; });
  std::call_once(flag, [&] { ++calls; });  // done: not run again
  EXPECT_EQ(calls, 3);
}

TEST(FastOnce, AWaiterRunsTheCallableWhenTheRunningOneThrows) {
  for (int round = 0; round < 20; ++round) {
    std::once_flag flag;
    std::atomic<int> attempts{0};
    std::atomic<int> succeeded{0}, threw{0};
    auto body = [&] {
      try {
        std::call_once(flag, [&] {
          if (attempts.fetch_add(1) == 0) {
            std::this_thread::sleep_for(std::chrono::milliseconds(2));  // let the others queue up
            throw std::runtime_error("first attempt fails");
          }
        });
        succeeded.fetch_add(1);
      } catch (const std::runtime_error&) {
        threw.fetch_add(1);
      }
    };
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t) threads.emplace_back(body);
    for (auto& t : threads) t.join();
    EXPECT_EQ(threw.load(), 1) << "round " << round;
    EXPECT_EQ(succeeded.load(), 3) << "round " << round;
    EXPECT_EQ(attempts.load(), 2) << "round " << round;
  }
}

}  // namespace
