// Writes the loop's telemetry rows as CSV off the RT thread: time, phase, and per joint the
// desired and measured position, the error, the learned correction (rad) and the command (V for
// motors, rad for servos).
#pragma once

#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

#include "core/control_loop.hpp"

namespace jointd::app {

class TelemetryCsv {
 public:
  TelemetryCsv(const std::filesystem::path& file, const std::vector<core::JointStack>& joints);
  void write(const core::TelemetryRow& row);
  void flush();

 private:
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::unique_ptr<std::FILE, Closer> file_;
};

}  // namespace jointd::app
