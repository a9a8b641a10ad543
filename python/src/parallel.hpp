#pragma once
// cf::python::parallel_for: [0, n) split into `jobs` contiguous chunks, one thread each (the calling thread
// takes the first). Each index is processed exactly once and by the same code whatever `jobs` is, so outputs
// written per index are identical for every thread count. The first exception is rethrown after all threads
// have finished.

#include <algorithm>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace cf::python {

template <typename Fn>  // Fn(std::size_t begin, std::size_t end)
void parallel_for(std::size_t n, unsigned jobs, Fn&& fn) {
  const std::size_t chunks = std::max<std::size_t>(1, std::min<std::size_t>(jobs ? jobs : 1, n));
  if (chunks <= 1) {
    if (n) fn(std::size_t{0}, n);
    return;
  }
  std::exception_ptr error;
  std::mutex mu;
  auto run = [&](std::size_t c) {
    try {
      fn(n * c / chunks, n * (c + 1) / chunks);
    } catch (...) {
      std::lock_guard<std::mutex> lk(mu);
      if (!error) error = std::current_exception();
    }
  };
  std::vector<std::thread> threads;
  threads.reserve(chunks - 1);
  for (std::size_t c = 1; c < chunks; ++c) threads.emplace_back(run, c);
  run(0);
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
}

/// `jobs` as given, or the hardware concurrency for 0.
unsigned resolve_jobs(int jobs);

}  // namespace cf::python
