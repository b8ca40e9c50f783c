#include "tables/periodic_saver.hpp"

namespace jointd::tables {

PeriodicSaver::PeriodicSaver(LearnedTables& tables, std::chrono::duration<double> period,
                             std::chrono::milliseconds export_timeout)
    : tables_(tables),
      period_(period),
      export_timeout_(export_timeout),
      thread_([this](const std::stop_token& stop) { run(stop); }) {}

PeriodicSaver::~PeriodicSaver() {
  thread_.request_stop();
  thread_.join();
}

void PeriodicSaver::run(const std::stop_token& stop) {
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(period_);
  auto next = std::chrono::steady_clock::now() + period;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      wake_.wait_until(lock, stop, next, [] { return false; });  // the period, or the stop
    }
    if (stop.stop_requested()) return;
    tables_.save_all(export_timeout_);
    next = std::chrono::steady_clock::now() + period;
  }
}

}  // namespace jointd::tables
