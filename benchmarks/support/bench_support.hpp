// Benchmark helpers: an allocations-per-call counter and a per-call latency distribution
// (median and worst case), reported as Google Benchmark counters.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <vector>

#include <benchmark/benchmark.h>

#include "allocation_guard.hpp"

namespace fulcrum::bench {

/// Runs `f` `calls` times under the allocation guard (outside the timed loop) and reports
/// `allocs/call` (operator new, malloc and Eigen detections, the larger of new/malloc plus Eigen).
template <class F>
void reportAllocations(benchmark::State& state, F&& f, std::size_t calls = 100) {
  test::AllocationCounts c;
  {
    test::AllocationGuard guard;
    for (std::size_t i = 0; i < calls; ++i) f();
    c = guard.counts();
  }
  const std::size_t heap = std::max(c.operator_new, c.malloc);
  state.counters["allocs/call"] = static_cast<double>(heap + c.eigen) / static_cast<double>(calls);
}

/// Times `f` call by call (outside the timed loop), `samples` times, and reports `p50_ns`, `p99_ns`
/// and `max_ns` (the worst case; on a shared machine it includes preemption by other processes);
/// the cost of reading the clock (median of empty calls) is subtracted.
template <class F>
void reportLatency(benchmark::State& state, F&& f, std::size_t samples = 20000) {
  using Clock = std::chrono::steady_clock;
  std::vector<double> t(samples), empty(samples);
  for (std::size_t i = 0; i < samples; ++i) {
    const auto a = Clock::now();
    const auto b = Clock::now();
    empty[i] = std::chrono::duration<double, std::nano>(b - a).count();
  }
  for (std::size_t i = 0; i < samples; ++i) {
    const auto a = Clock::now();
    f();
    const auto b = Clock::now();
    t[i] = std::chrono::duration<double, std::nano>(b - a).count();
  }
  std::nth_element(empty.begin(), empty.begin() + samples / 2, empty.end());
  const double overhead = empty[samples / 2];
  std::sort(t.begin(), t.end());
  state.counters["p50_ns"] = std::max(0.0, t[samples / 2] - overhead);
  state.counters["p99_ns"] = std::max(0.0, t[samples * 99 / 100] - overhead);
  state.counters["max_ns"] = std::max(0.0, t.back() - overhead);
}

}  // namespace fulcrum::bench
