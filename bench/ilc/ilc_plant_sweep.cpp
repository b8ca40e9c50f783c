// Prints the ILC's parameter sweeps on the delayed-joint plant as Markdown tables (the figures of
// docs/ilc.md): lead, learning gain, band and rate limit, one varied at a time around the
// defaults, 60 cycles each; the floor after 200 cycles; and the plant's response per harmonic
// that explains the band.
#include <cstdio>
#include <vector>

#include "ilc_plant_runs.hpp"

namespace {

using namespace jointd::ilc;
using namespace jointd::ilc::runs;

void print_header(const char* varied) {
  std::printf(
      "\n| plant delay | %s | cycle 0 | cycle 5 | cycle 20 | best | cycle 59 | 59 / best |\n",
      varied);
  std::printf("|---|---|---|---|---|---|---|---|\n");
}

void print_row(std::size_t delay, double value, const Settings& settings) {
  const std::vector<double> r = ilc_rms(delay, settings);
  std::printf("| %zu | %g | %.4f | %.4f | %.5f | %.2e | %.2e | %.2f |\n", delay, value, r[0], r[5],
              r[20], best(r), r.back(), r.back() / best(r));
}

}  // namespace

int main() {
  std::printf(
      "RMS tracking error per cycle, rad; defaults except the column varied, lead = delay.\n");
  print_header("lead_ticks");
  for (std::size_t delay : {6u, 12u}) {
    for (std::uint32_t lead : {0u, 3u, 6u, 9u, 12u, 18u, 24u})
      print_row(delay, lead, with(2, lead));
  }
  print_header("learning_gain");
  for (std::size_t delay : {6u, 12u}) {
    for (double gain : {0.1, 0.3, 0.5, 0.8, 1.0}) {
      Settings s = with(2, static_cast<std::uint32_t>(delay));
      s.learning_gain = gain;
      print_row(delay, gain, s);
    }
  }
  print_header("harmonics");
  for (std::size_t delay : {6u, 12u}) {
    for (std::uint32_t h : {0u, 1u, 2u, 3u, 4u, 5u, 8u}) {
      print_row(delay, h, with(h, static_cast<std::uint32_t>(delay)));
    }
  }
  print_header("rate_limit");
  for (std::size_t delay : {6u, 12u}) {
    for (double rate : {1.0, 0.02, 0.01, 0.005}) {
      Settings s = with(2, static_cast<std::uint32_t>(delay));
      s.rate_limit = rate;
      print_row(delay, rate, s);
    }
  }

  // Where the error settles: the part outside the band, the table's linear interpolation
  // between nodes; a table finer than the cycle's ticks can sample never learns.
  std::printf(
      "\n| plant delay | nodes | harmonics | cycle 59 | cycle 199 |\n|---|---|---|---|---|\n");
  for (std::uint32_t nodes : {72u, 200u, 720u}) {
    for (std::uint32_t h : {1u, 2u}) {
      const std::vector<double> r = ilc_rms(12, with(h, 12), 200, nodes);
      std::printf("| 12 | %u | %u | %.2e | %.2e |\n", nodes, h, r[59], r.back());
    }
  }

  std::printf(
      "\n| plant delay | harmonic | gain | lag (deg) | factor, lead = delay | lead = 0 |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (std::size_t delay : {6u, 12u}) {
    for (std::uint32_t k = 0; k <= 5; ++k) {
      const auto g = harmonic_response(delay, k);
      std::printf("| %zu | %u | %.3f | %.1f | %.3f | %.3f |\n", delay, k, std::abs(g),
                  lag_degrees(g), contraction(delay, k, static_cast<std::uint32_t>(delay)),
                  contraction(delay, k, 0));
    }
  }
}
