// Writes the loop's telemetry rows as CSV off the RT thread: time, phase, and per joint the
// desired and measured position, the error, the learned correction (rad) and the command (V for
// motors, rad for servos); with a balance estimate, then the centre of pressure and its margin
// (mm; empty where the balance was not measured).
#pragma once

#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include "core/control_loop.hpp"

namespace jointd::app {

class TelemetryCsv {
 public:
  TelemetryCsv(const std::filesystem::path& file, const std::vector<core::JointStack>& joints,
               bool balance);
  void write(const core::TelemetryRow& row);
  void flush();

 private:
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::unique_ptr<std::FILE, Closer> file_;
  bool balance_;
};

}  // namespace jointd::app
