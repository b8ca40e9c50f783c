// The ILC on the delayed-joint plant (tests/support/delayed_joint_plant.hpp): with the lead equal
// to the actuator delay it learns the cyclic load away without drift; which harmonics may be
// learned is decided by the plant's phase lag, predicted here from its measured frequency response;
// and it is measured beside FAM on the same plant. Figures: docs/ilc.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <complex>
#include <cstdio>
#include <numbers>
#include <numeric>
#include <vector>

#include "fam.hpp"
#include "ilc.hpp"
#include "ilc_plant_runs.hpp"

namespace jointd::ilc {
namespace {

using namespace runs;

class IlcOnDelayedPlant : public ::testing::TestWithParam<std::size_t> {};

TEST_P(IlcOnDelayedPlant, LeadEqualToTheDelayLearnsTheLoadAway) {
  const std::size_t delay = GetParam();
  const auto rms = ilc_rms(delay, with(2, delay));
  const double settled = mean_of_last(rms, 3);
  EXPECT_LT(settled, 0.05 * rms.front())
      << "first cycle " << rms.front() << " rad, last cycles " << settled << " rad";
}

TEST_P(IlcOnDelayedPlant, DoesNotDriftOverSixtyCycles) {
  const std::size_t delay = GetParam();
  const auto rms = ilc_rms(delay, with(2, delay));
  EXPECT_LT(mean_of_last(rms, 10), 2.0 * best(rms));
  // No cycle after the first 20 rises more than 5 % above the best so far.
  double best_so_far = rms.front();
  for (std::size_t c = 0; c < rms.size(); ++c) {
    if (c >= 20) {
      EXPECT_LE(rms[c], 1.05 * best_so_far) << "cycle " << c;
    }
    best_so_far = std::min(best_so_far, rms[c]);
  }
}

INSTANTIATE_TEST_SUITE_P(Delays, IlcOnDelayedPlant, ::testing::Values(6, 12),
                         [](const auto& info) { return "delay" + std::to_string(info.param); });

TEST(IlcBand, ConvergesExactlyWhenEveryHarmonicOfTheBandContracts) {
  constexpr std::size_t kDelay = 12;
  std::printf("| lead | band | worst factor | cycle 0 | best | cycle 59 |\n");
  for (std::uint32_t lead : {0u, 12u}) {
    for (std::uint32_t h = 1; h <= 5; ++h) {
      double worst_factor = 0;
      for (std::uint32_t k = 0; k <= h; ++k) {
        worst_factor = std::max(worst_factor, contraction(kDelay, k, lead));
      }
      const auto rms = ilc_rms(kDelay, with(h, lead));
      const bool converged = rms.back() < 0.01 * rms.front() && rms.back() <= 1.05 * best(rms);
      std::printf("| %2u | 0..%u | %.3f | %.4f | %.6f | %.6f |\n", lead, h, worst_factor,
                  rms.front(), best(rms), rms.back());
      EXPECT_EQ(converged, worst_factor < 1.0)
          << "lead " << lead << ", harmonics 0.." << h << ": worst factor " << worst_factor
          << ", first " << rms.front() << ", best " << best(rms) << ", last " << rms.back();
    }
  }
}

// The whole table of responses and factors: bench/ilc/ilc_plant_sweep.
TEST(IlcBand, DefaultBandContractsOnBothPlantsWithTheLead) {
  for (std::size_t delay : {6u, 12u}) {
    for (std::uint32_t k = 0; k <= Settings{}.harmonics; ++k) {
      const double factor = contraction(delay, k, static_cast<std::uint32_t>(delay));
      EXPECT_LT(factor, 1.0) << "delay " << delay << ", harmonic " << k;
    }
  }
}

TEST(IlcWithoutLead, TwelveTickPlantEndsMarkedlyWorseAtEveryBandAboveOne) {
  for (std::uint32_t h : {2u, 3u, 5u, 8u}) {
    const double with_lead = mean_of_last(ilc_rms(12, with(h, 12)), 3);
    const auto without = ilc_rms(12, with(h, 0));
    EXPECT_GT(mean_of_last(without, 3), 3.0 * with_lead)
        << "harmonics 0.." << h << ": with lead " << with_lead << " rad, without "
        << mean_of_last(without, 3) << " rad";
    EXPECT_GT(without.back(), 2.0 * best(without)) << "it improves, then diverges";
  }
}

TEST(IlcGain, AChangeMidRunActsFromTheNextUpdateAndKeepsConverging) {
  constexpr std::size_t kDelay = 12;
  const std::size_t ticks = Plant(Plant::Config{}).ticks_per_cycle();
  const std::size_t switch_tick = 20 * ticks + ticks / 2;  // half-way through cycle 20
  std::vector<double> steady_corrections;
  std::vector<double> switched_corrections;
  auto run = [&](bool switch_gain, std::vector<double>& corrections) {
    IlcController ilc(with(2, kDelay));
    Settings slow = ilc.learner.settings();
    slow.learning_gain = 0.1;
    ilc.learner.set(slow);
    return cycle_rms(kDelay, 40, [&](const Tick& t) {
      if (switch_gain && t.index == switch_tick) {
        Settings fast = ilc.learner.settings();
        fast.learning_gain = 0.5;
        ilc.learner.set(fast);
      }
      corrections.push_back(ilc(t));
      return corrections.back();
    });
  };
  const auto steady = run(false, steady_corrections);
  const auto switched = run(true, switched_corrections);
  // Bit-identical output up to the end of cycle 20: the gain acts at the update, no bump.
  const std::size_t first_update_after = 21 * ticks;
  for (std::size_t t = 0; t < first_update_after; ++t) {
    ASSERT_EQ(switched_corrections[t], steady_corrections[t]) << "tick " << t;
  }
  EXPECT_NE(switched_corrections[first_update_after], steady_corrections[first_update_after]);
  std::printf("cycle 39: L 0.1 throughout %.6f rad, 0.1 -> 0.5 at cycle 20.5 %.6f rad\n",
              steady.back(), switched.back());
  EXPECT_LT(switched.back(), 0.5 * steady.back())
      << "L 0.1 -> 0.5 learns faster: " << switched.back() << " vs " << steady.back() << " rad";
  EXPECT_LE(switched.back(), 1.05 * best(switched));
}

TEST(IlcLimits, RateLimitAndClampHoldOnThePlant) {
  Settings s = with(2, 12);
  s.rate_limit = 0.002;
  s.max_correction = 0.03;  // below what the load needs: the clamp binds
  IlcController ilc(s);
  std::vector<double> previous(72, 0.0);
  double largest_step = 0;
  double largest_output = 0;
  const auto rms = cycle_rms(12, 40, [&](const Tick& t) {
    const double correction = ilc(t);
    largest_output = std::max(largest_output, std::abs(correction));
    if (t.phase == 0) {
      const auto table = ilc.learner.table();
      for (std::size_t n = 0; n < table.size(); ++n) {
        largest_step = std::max(largest_step, std::abs(table[n] - previous[n]));
        previous[n] = table[n];
      }
    }
    return correction;
  });
  EXPECT_LE(largest_step, 0.002 + 1e-15);
  EXPECT_LE(largest_output, 0.03);
  EXPECT_GT(ilc.learner.counters().rate_limited, 0u);
  EXPECT_GT(ilc.learner.counters().clamped, 0u);
  EXPECT_LT(rms.back(), rms.front()) << "a bounded table still helps";
}

// FAM as the test of plugins/fam tunes it for this plant (the paper's every-active rule per
// update, actuator queue = delay), and FAM with a per-cycle gain as close to the ILC's as its
// options allow (weighted rule, alpha 0.3 per cycle).
std::vector<double> fam_rms(std::size_t delay, const fam::Settings& settings) {
  fam::Learner learner(36, 64, 2.0);
  learner.set(settings);
  return cycle_rms(delay, kCycles, [&](const Tick& t) {
    fam::Learner::Inputs in;
    in.phase = t.phase;
    in.position_desired = t.desired;
    in.position_measured = t.measured;
    in.period_ticks = t.period_ticks;
    in.learn = true;
    return learner.step(in);
  });
}

TEST(IlcBesideFam, SameDelayedPlantSixtyCycles) {
  std::printf(
      "| plant delay | learner | cycle 0 | cycle 10 | cycle 20 | best | last 3 | last 10 |\n");
  for (std::size_t delay : {6u, 12u}) {
    const auto d = static_cast<std::uint32_t>(delay);
    const auto ilc = ilc_rms(delay, with(2, d));
    const auto fam_paper =
        fam_rms(delay, {.alpha = 0.02, .actuator_delay_ticks = d, .max_correction = 0.5});
    const auto fam_cycle = fam_rms(delay, {.alpha = 0.3,
                                           .alpha_mode = fam::AlphaMode::kPerCycle,
                                           .rule = fam::UpdateRule::kWeighted,
                                           .actuator_delay_ticks = d,
                                           .max_correction = 0.5});
    const auto row = [&](const char* name, const std::vector<double>& r) {
      std::printf("| %zu ticks | %s | %.4f | %.4f | %.4f | %.6f | %.6f | %.6f |\n", delay, name,
                  r[0], r[10], r[20], best(r), mean_of_last(r, 3), mean_of_last(r, 10));
    };
    row("ILC default, lead = delay", ilc);
    row("FAM every_active, alpha 0.02 per update", fam_paper);
    row("FAM weighted, alpha 0.3 per cycle", fam_cycle);
    EXPECT_LT(mean_of_last(ilc, 3), 0.1 * mean_of_last(fam_paper, 3)) << "delay " << delay;
    EXPECT_LT(mean_of_last(ilc, 3), 0.1 * mean_of_last(fam_cycle, 3)) << "delay " << delay;
  }
}

}  // namespace
}  // namespace jointd::ilc
