// Costs of the RT hand-offs: what the RT thread pays per tick to pick up parameters (TripleBuffer)
// and to emit a telemetry record (SpscRing), uncontended and with the other side busy.
#include <jointd/controller_abi.h>
#include <jointd/rt/latency_histogram.hpp>
#include <jointd/rt/spsc_ring.hpp>
#include <jointd/rt/triple_buffer.hpp>

#include <benchmark/benchmark.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <thread>

namespace {

using jointd::rt::SpscRing;
using jointd::rt::TripleBuffer;
using Params = std::array<double, JOINTD_MAX_PARAMS>;

// A 21-joint telemetry record: desired, measured, error, FAM correction, command per joint.
struct TelemetryRecord {
  std::uint64_t tick = 0;
  std::array<std::array<double, 5>, 21> joints{};
};
using TelemetryRing = SpscRing<TelemetryRecord, 1024>;

// The RT thread's common case: nothing new since the last tick.
void BM_TripleBufferFetchNothingNew(benchmark::State& state) {
  TripleBuffer<Params> buffer(Params{});
  for (auto _ : state) {
    benchmark::DoNotOptimize(buffer.fetch());
    benchmark::DoNotOptimize(buffer.current()[0]);
  }
}
BENCHMARK(BM_TripleBufferFetchNothingNew);

// One parameter change end to end in one thread: publish, fetch, acknowledge.
void BM_TripleBufferPublishFetchAcknowledge(benchmark::State& state) {
  TripleBuffer<Params> buffer(Params{});
  Params params{};
  std::uint64_t tick = 0;
  for (auto _ : state) {
    params[0] = static_cast<double>(++tick);
    buffer.publish(params);
    buffer.fetch();
    buffer.acknowledge(tick);
    benchmark::DoNotOptimize(buffer.current()[0]);
  }
}
BENCHMARK(BM_TripleBufferPublishFetchAcknowledge);

void BM_TripleBufferPublish(benchmark::State& state) {
  TripleBuffer<Params> buffer(Params{});
  Params params{};
  for (auto _ : state) {
    params[0] += 1.0;
    benchmark::DoNotOptimize(buffer.publish(params));
  }
}
BENCHMARK(BM_TripleBufferPublish);

// The reader's fetch while another thread publishes without pause (worst case for the cache).
void BM_TripleBufferFetchWhileWriterPublishes(benchmark::State& state) {
  TripleBuffer<Params> buffer(Params{});
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    Params params{};
    while (!stop.load(std::memory_order_relaxed)) {
      params[0] += 1.0;
      buffer.publish(params);
    }
  });
  std::uint64_t fresh = 0;
  for (auto _ : state) {
    fresh += buffer.fetch() ? 1 : 0;
    benchmark::DoNotOptimize(buffer.current()[JOINTD_MAX_PARAMS - 1]);
  }
  stop.store(true);
  writer.join();
  state.counters["fresh_fraction"] =
      static_cast<double>(fresh) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_TripleBufferFetchWhileWriterPublishes)->UseRealTime();

void BM_SpscRingPushPop(benchmark::State& state) {
  auto ring = std::make_unique<TelemetryRing>();
  TelemetryRecord record;
  for (auto _ : state) {
    ++record.tick;
    ring->try_push(record);
    ring->try_pop(record);
    benchmark::DoNotOptimize(record.tick);
  }
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(sizeof(TelemetryRecord)));
}
BENCHMARK(BM_SpscRingPushPop);

// Small records (8 B), to separate index traffic from copying.
void BM_SpscRingPushPopSmall(benchmark::State& state) {
  auto ring = std::make_unique<SpscRing<std::uint64_t, 1024>>();
  std::uint64_t value = 0;
  for (auto _ : state) {
    ring->try_push(++value);
    ring->try_pop(value);
    benchmark::DoNotOptimize(value);
  }
}
BENCHMARK(BM_SpscRingPushPopSmall);

// The RT thread pushing flat out while a consumer thread drains: the cost of a push under
// contention, and how many 21-joint records per second the consumer takes (the RT thread makes
// 250).
void BM_SpscRingPushWhileConsumerDrains(benchmark::State& state) {
  auto ring = std::make_unique<TelemetryRing>();
  std::atomic<bool> stop{false};
  std::thread consumer([&] {
    std::uint64_t sum = 0;
    while (!stop.load(std::memory_order_relaxed)) {
      ring->drain([&](const TelemetryRecord& r) { sum += r.tick; });
    }
    benchmark::DoNotOptimize(sum);
  });
  TelemetryRecord record;
  std::uint64_t drops = 0;
  for (auto _ : state) {
    ++record.tick;
    drops += ring->try_push(record) ? 0 : 1;
  }
  stop.store(true);
  consumer.join();
  state.counters["drop_fraction"] =
      static_cast<double>(drops) / static_cast<double>(state.iterations());
  // What the logger thread keeps up with: records that made it through, per second.
  state.counters["delivered_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations() - drops), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SpscRingPushWhileConsumerDrains)->UseRealTime();

void BM_LatencyHistogramRecord(benchmark::State& state) {
  auto histogram = std::make_unique<jointd::rt::LatencyHistogram>();
  std::int64_t ns = 0;
  for (auto _ : state) {
    ns = (ns + 7919) % 200'000;
    histogram->record(std::chrono::nanoseconds(ns));
  }
  benchmark::DoNotOptimize(histogram->snapshot().count());
}
BENCHMARK(BM_LatencyHistogramRecord);

}  // namespace

BENCHMARK_MAIN();
