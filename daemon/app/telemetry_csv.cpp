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

// A row is formatted into line_ with std::to_chars, which is printf's %.6g / %.Nf to the byte
// (C locale) at a fraction of its cost, and written with one fwrite: the experiments write
// ~140 values a row at 50 Hz, and fprintf per value cost more CPU than the rest of the daemon
// (docs/performance.md, "The whole reproduction").
void TelemetryCsv::write(const core::TelemetryRow& row) {
  line_.clear();
  append(row.time, std::chars_format::fixed, 3);
  line_.push_back(',');
  append(row.phase, std::chars_format::fixed, 4);
  for (std::uint32_t j = 0; j < row.joint_count; ++j) {
    for (const double value : core::joint_sample_values(row.joints[j])) {
      line_.push_back(',');
      append(value, std::chars_format::general, 6);
    }
  }
  for (std::size_t f = 0; f < cells_.size(); ++f) {
    const hal::FootState& foot = row.feet[f];
    for (std::size_t c = 0; c < cells_[f]; ++c) {
      line_.push_back(',');
      if (foot.valid) append(foot.force[c], std::chars_format::general, 6);
    }
  }
  if (balance_) {
    for (const double mm : {row.cop.x * 1e3, row.cop.y * 1e3, row.margin * 1e3}) {
      line_.push_back(',');
      if (row.balance_valid) append(mm, std::chars_format::fixed, 2);
    }
  }
  line_.push_back('\n');
  std::fwrite(line_.data(), 1, line_.size(), file_.get());
}

void TelemetryCsv::append(double value, std::chars_format format, int precision) {
  // room for any double: fixed with DBL_MAX is 309 integer digits, a sign, a point and precision
  char text[320];
  const char* end = std::to_chars(text, text + sizeof text, value, format, precision).ptr;
  line_.append(text, static_cast<std::size_t>(end - text));
}

void TelemetryCsv::flush() {
  std::fflush(file_.get());
}

}  // namespace jointd::app
