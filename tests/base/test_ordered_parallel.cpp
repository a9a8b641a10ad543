#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

#include "cf/base/ordered_parallel.hpp"

namespace {

std::vector<int> run(unsigned jobs, int n, std::size_t window, std::atomic<int>* max_in_flight = nullptr) {
  int i = 0;
  std::atomic<int> in_flight{0};
  std::vector<int> out;
  cf::ordered_parallel<int, int>(
      [&]() -> std::optional<int> {
        if (i >= n) return std::nullopt;
        ++in_flight;
        if (max_in_flight) *max_in_flight = std::max(max_in_flight->load(), in_flight.load());
        return i++;
      },
      [](int& v) {
        // Uneven work so later items often finish first.
        std::this_thread::sleep_for(std::chrono::microseconds((v * 7919) % 13 * 50));
        return v * v;
      },
      [&](int& v) {
        --in_flight;
        out.push_back(v);
      },
      jobs, window);
  return out;
}

}  // namespace

TEST(OrderedParallel, OutputOrderIsInputOrderForEveryThreadCount) {
  const auto ref = run(1, 200, 0);
  ASSERT_EQ(ref.size(), 200u);
  for (int k = 0; k < 200; ++k) ASSERT_EQ(ref[k], k * k);
  for (unsigned jobs : {2u, 3u, 8u}) EXPECT_EQ(run(jobs, 200, 0), ref) << "jobs=" << jobs;
}

TEST(OrderedParallel, InFlightItemsAreBoundedByTheWindow) {
  std::atomic<int> max_in_flight{0};
  run(4, 300, 5, &max_in_flight);
  EXPECT_LE(max_in_flight.load(), 5);
  EXPECT_GE(max_in_flight.load(), 2);
}

TEST(OrderedParallel, EmptyInput) { EXPECT_TRUE(run(3, 0, 0).empty()); }

TEST(OrderedParallel, WorkerExceptionIsRethrown) {
  int i = 0;
  std::vector<int> sunk;
  EXPECT_THROW((cf::ordered_parallel<int, int>(
                   [&]() -> std::optional<int> { return i < 100 ? std::optional<int>(i++) : std::nullopt; },
                   [](int& v) {
                     if (v == 37) throw std::runtime_error("boom");
                     return v;
                   },
                   [&](int& v) { sunk.push_back(v); }, 2)),
               std::runtime_error);
  // Nothing after the failing item reaches the sink out of order.
  for (std::size_t k = 0; k < sunk.size(); ++k) EXPECT_EQ(sunk[k], static_cast<int>(k));
  EXPECT_LT(sunk.size(), 37u + 1);
}
