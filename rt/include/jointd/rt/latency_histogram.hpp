// Wake-up latency histogram: recorded on the real-time thread, read anywhere.
//
// Buckets are 1 us wide from 0 to 4.096 ms (the range where a healthy loop lives, at the
// resolution cyclictest reports), then 16 buckets per doubling up to about 17 s (6 % resolution),
// then one overflow bucket (rt/log_histogram.hpp).
#pragma once

#include <jointd/rt/log_histogram.hpp>

namespace jointd::rt {

using LatencySummary = HistogramSummary;
using LatencyHistogram = LogLinearHistogram<1000, 12, 4, 12>;

}  // namespace jointd::rt
