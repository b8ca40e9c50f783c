#include "app/telemetry_csv.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace jointd::app {

TelemetryCsv::TelemetryCsv(const std::filesystem::path& file,
                           const std::vector<core::JointStack>& joints,
                           std::span<const hal::FootInfo> feet, bool balance)
    : file_(std::fopen(file.c_str(), "w")), balance_(balance) {
  if (!file_) {
    throw std::runtime_error("cannot write telemetry to " + file.string() + ": " +
                             std::strerror(errno));
  }
  std::fputs("time_s,phase", file_.get());
  for (const auto& joint : joints) {
    for (const char* value : core::kJointSampleNames) {
      const bool in_rad = std::strcmp(value, "command") != 0;  // the actuator's unit
      std::fprintf(file_.get(), ",%s.%s%s", joint.info.name.c_str(), value, in_rad ? "_rad" : "");
    }
  }
  for (const hal::FootInfo& foot : feet) {
    for (std::size_t c = 0; c < foot.cells; ++c) {
      std::fprintf(file_.get(), ",%s.f%zu_n", foot.name.c_str(), c);
    }
    cells_.push_back(foot.cells);
  }
  if (balance_) std::fputs(",cop_x_mm,cop_y_mm,margin_mm", file_.get());
  std::fputc('\n', file_.get());
}

void TelemetryCsv::write(const core::TelemetryRow& row) {
  std::fprintf(file_.get(), "%.3f,%.4f", row.time, row.phase);
  for (std::uint32_t j = 0; j < row.joint_count; ++j) {
    for (const double value : core::joint_sample_values(row.joints[j])) {
      std::fprintf(file_.get(), ",%.6g", value);
    }
  }
  for (std::size_t f = 0; f < cells_.size(); ++f) {
    const hal::FootState& foot = row.feet[f];
    for (std::size_t c = 0; c < cells_[f]; ++c) {
      if (foot.valid) {
        std::fprintf(file_.get(), ",%.6g", foot.force[c]);
      } else {
        std::fputc(',', file_.get());
      }
    }
  }
  if (balance_ && row.balance_valid) {
    std::fprintf(file_.get(), ",%.2f,%.2f,%.2f", row.cop.x * 1e3, row.cop.y * 1e3,
                 row.margin * 1e3);
  } else if (balance_) {
    std::fputs(",,,", file_.get());
  }
  std::fputc('\n', file_.get());
}

void TelemetryCsv::flush() {
  std::fflush(file_.get());
}

}  // namespace jointd::app
