#pragma once
// Ordered parallel map over a stream: items are produced in order by `next`, processed by `work` on up to
// `jobs` threads, and handed to `sink` strictly in input order. At most `window` items are in flight, so
// memory does not grow with the input. Output is therefore identical for every thread count.

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace cf {

/// `next()` returns the next input or nullopt at the end (called from one thread at a time, in order).
/// `work(in)` may run concurrently. `sink(out)` runs in input order on the calling thread.
/// The first exception thrown by `next`, `work` or `sink` is rethrown after all threads have stopped.
template <typename In, typename Out>
void ordered_parallel(std::function<std::optional<In>()> next, std::function<Out(In&)> work,
                      std::function<void(Out&)> sink, unsigned jobs, std::size_t window = 0) {
  if (jobs <= 1) {
    while (auto in = next()) {
      Out out = work(*in);
      sink(out);
    }
    return;
  }
  if (window == 0) window = 4 * static_cast<std::size_t>(jobs);
  struct Slot {
    std::optional<In> in;
    std::optional<Out> out;
    bool taken = false;
  };
  std::mutex mu;
  std::condition_variable cv;
  std::deque<Slot> slots;  // slots.front() is the oldest item not yet sunk
  bool input_done = false;
  bool failed = false;
  std::exception_ptr error;

  auto fail = [&](std::exception_ptr e) {
    std::lock_guard<std::mutex> lk(mu);
    if (!error) error = e;
    failed = true;
    cv.notify_all();
  };

  auto worker = [&]() {
    for (;;) {
      std::unique_lock<std::mutex> lk(mu);
      Slot* mine = nullptr;
      cv.wait(lk, [&] {
        if (failed) return true;
        for (auto& s : slots)
          if (!s.taken && s.in) {
            mine = &s;
            return true;
          }
        return input_done;
      });
      if (failed || (!mine && input_done)) return;
      mine->taken = true;
      In in = std::move(*mine->in);
      mine->in.reset();
      lk.unlock();
      try {
        Out out = work(in);
        lk.lock();
        mine->out = std::move(out);  // deque element addresses are stable under push_back/pop_front
        cv.notify_all();
      } catch (...) {
        fail(std::current_exception());
        return;
      }
    }
  };

  std::vector<std::thread> threads;
  threads.reserve(jobs);
  for (unsigned i = 0; i < jobs; ++i) threads.emplace_back(worker);

  try {
    for (;;) {
      std::unique_lock<std::mutex> lk(mu);
      // Sink finished items in order.
      while (!slots.empty() && slots.front().out) {
        Out out = std::move(*slots.front().out);
        slots.pop_front();
        lk.unlock();
        sink(out);
        lk.lock();
      }
      if (failed) break;
      if (input_done && slots.empty()) break;
      if (!input_done && slots.size() < window) {
        lk.unlock();
        std::optional<In> in = next();
        lk.lock();
        if (in) {
          slots.push_back(Slot{std::move(in), std::nullopt, false});
        } else {
          input_done = true;
        }
        cv.notify_all();
        continue;
      }
      cv.wait(lk, [&] { return failed || (!slots.empty() && slots.front().out.has_value()); });
    }
  } catch (...) {
    fail(std::current_exception());
  }
  {
    std::lock_guard<std::mutex> lk(mu);
    input_done = true;  // idle workers see no untaken slot and return
    cv.notify_all();
  }
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace cf
