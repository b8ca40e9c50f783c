// FAM cost per joint per 50 Hz tick, and the same 36 x 64 table evaluated by fuzzylite as a
// 2,304-rule Takagi-Sugeno engine (triangular terms, product AND, weighted-average output), in one
// run; the ratio is printed at the end. Both engines are checked to agree before timing.
#include <benchmark/benchmark.h>
#include <fl/Headers.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include "fam.hpp"

namespace {

using jointd::fam::Learner;
using jointd::fam::Table;

constexpr std::uint32_t kPhaseSets = 36;
constexpr std::uint32_t kErrorSets = 64;
constexpr double kErrorRange = 0.1;

void fill(Table& table) {
  for (std::uint32_t p = 0; p < kPhaseSets; ++p) {
    for (std::uint32_t e = 0; e < kErrorSets; ++e)
      table.cell(p, e) = 0.01 * std::sin(0.3 * p + 0.1 * e);
  }
}

// Inputs that sweep the table like a joint in a cyclic motion. The phase stays in [0, 35/36] and
// the error inside the range, where fuzzylite's plain triangles match the FAM's wrap and clamp.
struct InputSweep {
  double phase(int i) const { return std::fmod(i * 0.00137, 35.0 / 36.0); }
  double error(int i) const { return 0.09 * std::sin(i * 0.0071); }
};

// Term names "p3", "e10", "c3_10" (built with append: GCC 12 warns falsely on "p" + to_string).
std::string term(char prefix, std::uint32_t i) {
  std::string name(1, prefix);
  name += std::to_string(i);
  return name;
}
std::string cell_term(std::uint32_t p, std::uint32_t e) {
  std::string name = term('c', p);
  name += '_';
  name += std::to_string(e);
  return name;
}

std::unique_ptr<fl::Engine> make_fuzzylite_engine(const Table& table) {
  auto engine = std::make_unique<fl::Engine>("fam");
  auto* phase = new fl::InputVariable("phase", 0.0, 1.0);
  const double phase_width = 1.0 / kPhaseSets;
  for (std::uint32_t p = 0; p < kPhaseSets; ++p) {
    const double c = p * phase_width;
    phase->addTerm(new fl::Triangle(term('p', p), c - phase_width, c, c + phase_width));
  }
  auto* error = new fl::InputVariable("error", -kErrorRange, kErrorRange);
  const double error_width = 2 * kErrorRange / (kErrorSets - 1);
  for (std::uint32_t e = 0; e < kErrorSets; ++e) {
    const double c = -kErrorRange + e * error_width;
    error->addTerm(new fl::Triangle(term('e', e), c - error_width, c, c + error_width));
  }
  auto* out = new fl::OutputVariable("correction", -1.0, 1.0);
  out->setAggregation(fl::null);
  out->setDefuzzifier(new fl::WeightedAverage("TakagiSugeno"));
  for (std::uint32_t p = 0; p < kPhaseSets; ++p) {
    for (std::uint32_t e = 0; e < kErrorSets; ++e) {
      out->addTerm(new fl::Constant(cell_term(p, e), table.cells()[p * kErrorSets + e]));
    }
  }
  engine->addInputVariable(phase);
  engine->addInputVariable(error);
  engine->addOutputVariable(out);
  auto* rules = new fl::RuleBlock("rules");
  rules->setConjunction(new fl::AlgebraicProduct);
  rules->setImplication(fl::null);
  rules->setActivation(new fl::General);
  for (std::uint32_t p = 0; p < kPhaseSets; ++p) {
    for (std::uint32_t e = 0; e < kErrorSets; ++e) {
      const std::string text = "if phase is " + term('p', p) + " and error is " + term('e', e) +
                               " then correction is " + cell_term(p, e);
      rules->addRule(fl::Rule::parse(text, engine.get()));
    }
  }
  engine->addRuleBlock(rules);
  return engine;
}

Table& shared_table() {
  static Table table = [] {
    Table t(kPhaseSets, kErrorSets, kErrorRange);
    fill(t);
    return t;
  }();
  return table;
}

void BM_FamEvaluate(benchmark::State& state) {
  const Table& table = shared_table();
  const InputSweep sweep;
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(table.evaluate(sweep.phase(i), sweep.error(i)));
    ++i;
  }
}
BENCHMARK(BM_FamEvaluate);

// The whole per-joint tick: queues, learning on the four cells of the delayed input, evaluation.
void BM_FamEvaluateAndLearn(benchmark::State& state) {
  Learner learner(kPhaseSets, kErrorSets, kErrorRange);
  learner.set(jointd::fam::Settings{.alpha = 0.2, .actuator_delay_ticks = 12});
  const InputSweep sweep;
  int i = 0;
  for (auto _ : state) {
    Learner::Inputs in;
    in.phase = sweep.phase(i);
    in.position_desired = sweep.error(i);
    in.position_measured = 0.5 * sweep.error(i + 7);
    in.period_ticks = 400;
    in.learn = true;
    benchmark::DoNotOptimize(learner.step(in));
    ++i;
  }
}
BENCHMARK(BM_FamEvaluateAndLearn);

void BM_FuzzyliteEvaluate(benchmark::State& state) {
  auto engine = make_fuzzylite_engine(shared_table());
  fl::InputVariable* phase = engine->getInputVariable("phase");
  fl::InputVariable* error = engine->getInputVariable("error");
  fl::OutputVariable* out = engine->getOutputVariable("correction");
  const InputSweep sweep;
  int i = 0;
  for (auto _ : state) {
    phase->setValue(sweep.phase(i));
    error->setValue(sweep.error(i));
    engine->process();
    benchmark::DoNotOptimize(out->getValue());
    ++i;
  }
}
BENCHMARK(BM_FuzzyliteEvaluate);

// The two engines must compute the same function, or the ratio means nothing.
bool engines_agree() {
  const Table& table = shared_table();
  auto engine = make_fuzzylite_engine(table);
  const InputSweep sweep;
  double worst = 0;
  for (int i = 0; i < 2000; i += 7) {
    engine->getInputVariable("phase")->setValue(sweep.phase(i));
    engine->getInputVariable("error")->setValue(sweep.error(i));
    engine->process();
    const double diff = std::abs(engine->getOutputVariable("correction")->getValue() -
                                 table.evaluate(sweep.phase(i), sweep.error(i)));
    worst = std::max(worst, diff);
  }
  std::printf("fam vs fuzzylite: largest output difference %.3g over 286 inputs\n", worst);
  return worst < 1e-9;
}

class RecordingReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) ns_per_op[run.benchmark_name()] = run.GetAdjustedCPUTime();
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> ns_per_op;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (!engines_agree()) {
    std::fprintf(stderr, "fam_bench: FAM and fuzzylite disagree; the comparison is void\n");
    return 1;
  }
  RecordingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto& t = reporter.ns_per_op;
  if (t.count("BM_FamEvaluate") && t.count("BM_FuzzyliteEvaluate")) {
    std::printf("fuzzylite / FAM evaluate: %.0fx (FAM %.1f ns, fuzzylite %.0f ns)\n",
                t.at("BM_FuzzyliteEvaluate") / t.at("BM_FamEvaluate"), t.at("BM_FamEvaluate"),
                t.at("BM_FuzzyliteEvaluate"));
  }
  if (t.count("BM_FamEvaluateAndLearn")) {
    std::printf("FAM evaluate + learn per joint per tick: %.1f ns\n",
                t.at("BM_FamEvaluateAndLearn"));
  }
  benchmark::Shutdown();
  return 0;
}
