// The periodic save of every learned table, on a thread of its own: a save waits for exports and
// for fsync, which on a slow or frozen state directory can take seconds, so it holds up nothing
// else — not the main thread's draining of the loop's rings, not systemd's watchdog
// (app/systemd_notify.hpp), never the RT thread.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <stop_token>
#include <thread>

#include "tables/learned_tables.hpp"

namespace jointd::tables {

class PeriodicSaver {
 public:
  // Saves every `period` from now on, each export waiting at most `export_timeout`.
  PeriodicSaver(LearnedTables& tables, std::chrono::duration<double> period,
                std::chrono::milliseconds export_timeout);
  // No save starts from now on; one in progress goes on. Does not wait.
  void request_stop() noexcept { thread_.request_stop(); }
  // Waits for a save in progress to finish, then ends the thread.
  ~PeriodicSaver();
  PeriodicSaver(const PeriodicSaver&) = delete;
  PeriodicSaver& operator=(const PeriodicSaver&) = delete;

 private:
  void run(const std::stop_token& stop);

  LearnedTables& tables_;
  std::chrono::duration<double> period_;
  std::chrono::milliseconds export_timeout_;
  std::mutex mutex_;
  std::condition_variable_any wake_;
  std::jthread thread_;  // last: started once the members it uses exist
};

}  // namespace jointd::tables
