// The RT side of a learned-table export and import (the learner ops the control loop runs from its
// mailbox) for the largest table the plugins' declared ranges allow, beside two peers of the same
// size measured in the same run: a plain memcpy, and the path the RT thread ran before the
// checksum moved off it (bitwise CRC-32 over the payload, then the copy). The ratios are printed at
// the end; docs/performance.md quotes them.
#include <benchmark/benchmark.h>

#include <jointd/learned_state.hpp>

#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "params.hpp"
#include "plugin_loader.hpp"

namespace {

using jointd::loader::ControllerPlugin;

const ControllerPlugin& plugin(const char* name) {
  static std::map<std::string, ControllerPlugin> plugins;
  auto found = plugins.find(name);
  if (found == plugins.end()) {
    const std::array dirs{std::filesystem::path(JOINTD_PLUGIN_BUILD_DIR)};
    found = plugins.emplace(name, jointd::loader::load_controller_plugin_by_name(name, dirs)).first;
  }
  return found->second;
}

// An instance of `name` with each parameter in `largest` at its declared maximum: the largest
// table its declarations allow.
class LargestTable {
 public:
  LargestTable(const char* name, std::initializer_list<const char*> largest)
      : d_(plugin(name).descriptor()), values_(jointd::loader::default_param_values(d_)) {
    for (const char* param : largest) {
      const std::size_t i = *jointd::loader::find_param(d_, param);
      values_[i] = d_.params[i].max_value;
    }
    const jointd_create_info info{"knee", 0.02};
    self_ = d_.create(&info);
    std::array<char, 256> err{};
    if (d_.configure(self_, values_.data(), err.data(), err.size()) != 0) {
      std::fprintf(stderr, "table_bench: %s: %s\n", name, err.data());
      std::exit(1);
    }
    blob_.resize(d_.learner->state_size(self_));
    d_.learner->export_state(self_, blob_.data(), blob_.size());
    jointd::learned::seal(blob_);
  }
  ~LargestTable() { d_.destroy(self_); }
  LargestTable(const LargestTable&) = delete;
  LargestTable& operator=(const LargestTable&) = delete;

  int rt_export() { return d_.learner->export_state(self_, blob_.data(), blob_.size()); }
  int rt_import() {
    return d_.learner->import_state(self_, blob_.data(), blob_.size(), err_.data(), err_.size());
  }
  std::span<std::byte> blob() { return blob_; }
  std::size_t cells() const { return (blob_.size() - sizeof(jointd::learned::Header)) / 8; }

 private:
  const jointd_controller_descriptor& d_;
  std::vector<double> values_;
  void* self_ = nullptr;
  std::vector<std::byte> blob_;
  std::array<char, 256> err_{};
};

LargestTable& largest_fam() {
  static LargestTable table("fam", {"phase_sets", "error_sets"});
  return table;
}

LargestTable& largest_ilc() {
  static LargestTable table("ilc", {"nodes"});
  return table;
}

void report_size(benchmark::State& state, LargestTable& table) {
  state.counters["cells"] = static_cast<double>(table.cells());
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * table.blob().size()));
}

void BM_FamRtExport(benchmark::State& state) {
  LargestTable& table = largest_fam();
  for (auto _ : state) benchmark::DoNotOptimize(table.rt_export());
  report_size(state, table);
}
BENCHMARK(BM_FamRtExport);

void BM_FamRtImport(benchmark::State& state) {
  LargestTable& table = largest_fam();
  for (auto _ : state) benchmark::DoNotOptimize(table.rt_import());
  report_size(state, table);
}
BENCHMARK(BM_FamRtImport);

// Peer: the same bytes copied by memcpy.
void BM_FamMemcpy(benchmark::State& state) {
  LargestTable& table = largest_fam();
  std::vector<std::byte> copy(table.blob().size());
  for (auto _ : state) {
    std::memcpy(copy.data(), table.blob().data(), copy.size());
    benchmark::ClobberMemory();
  }
  report_size(state, table);
}
BENCHMARK(BM_FamMemcpy);

// Peer: what the RT thread did before — the bitwise CRC-32 of the payload, then the copy.
void BM_FamOldCrcPath(benchmark::State& state) {
  LargestTable& table = largest_fam();
  std::vector<std::byte> copy(table.blob().size());
  const auto payload = table.blob().subspan(sizeof(jointd::learned::Header));
  for (auto _ : state) {
    benchmark::DoNotOptimize(jointd::learned::crc32(payload));
    std::memcpy(copy.data(), table.blob().data(), copy.size());
    benchmark::ClobberMemory();
  }
  report_size(state, table);
}
BENCHMARK(BM_FamOldCrcPath);

void BM_IlcRtExport(benchmark::State& state) {
  LargestTable& table = largest_ilc();
  for (auto _ : state) benchmark::DoNotOptimize(table.rt_export());
  report_size(state, table);
}
BENCHMARK(BM_IlcRtExport);

void BM_IlcRtImport(benchmark::State& state) {
  LargestTable& table = largest_ilc();
  for (auto _ : state) benchmark::DoNotOptimize(table.rt_import());
  report_size(state, table);
}
BENCHMARK(BM_IlcRtImport);

class RecordingReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    // One figure a benchmark: its run, or with --benchmark_repetitions the median.
    for (const Run& run : runs) {
      if (run.run_type == Run::RT_Aggregate && run.aggregate_name != "median") continue;
      ns_per_op[run.run_name.function_name] = run.GetAdjustedCPUTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> ns_per_op;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto& t = reporter.ns_per_op;
  const auto ratio = [&t](const char* a, const char* b) {
    if (t.count(a) == 0 || t.count(b) == 0) return;
    std::printf("%s / %s: %.2f\n", a, b, t.at(a) / t.at(b));
  };
  std::printf("largest FAM table: %zu cells; largest ILC table: %zu cells\n", largest_fam().cells(),
              largest_ilc().cells());
  ratio("BM_FamRtExport", "BM_FamMemcpy");
  ratio("BM_FamRtImport", "BM_FamMemcpy");
  ratio("BM_FamOldCrcPath", "BM_FamRtExport");
  benchmark::Shutdown();
  return 0;
}
