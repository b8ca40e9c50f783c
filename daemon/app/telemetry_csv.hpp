// Writes the loop's telemetry rows as CSV off the RT thread: time, phase, per joint the values of
// core::JointSample under their one naming (`<joint>.desired_rad`, `.measured_rad`, `.error_rad`,
// `.correction_rad`, `.command` in V for motors and rad for servos, `.commanded_rad`), then per
// foot of the backend each load cell's force, `<foot>.f<cell>_n` (N; empty while the foot's reading
// is invalid); with a balance estimate, then the centre of pressure and its margin (`cop_x_mm`,
// `cop_y_mm`, `margin_mm`; empty where it was not measured).
#pragma once

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/control_loop.hpp"

namespace jointd::app {

class TelemetryCsv {
 public:
  TelemetryCsv(const std::filesystem::path& file, const std::vector<core::JointStack>& joints,
               std::span<const hal::FootInfo> feet, bool balance);
  void write(const core::TelemetryRow& row);
  void flush();

 private:
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  void append(double value, std::chars_format format, int precision);

  std::unique_ptr<std::FILE, Closer> file_;
  std::string line_;                // the row being formatted; its capacity is kept from row to row
  std::vector<std::size_t> cells_;  // per foot
  bool balance_;
};

}  // namespace jointd::app
