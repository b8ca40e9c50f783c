// The telemetry CSV's text is printf's: every cell of a row, written through TelemetryCsv, equals
// snprintf's "%.6g" (joint values, load cells), "%.3f"/"%.4f" (time, phase) and "%.2f" (CoP and
// margin in mm) of the same double, byte for byte, over values that exercise the formats' corners
// (powers of ten at the fixed/exponent switch, rounding ties, subnormals, infinities, NaN, -0).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "app/telemetry_csv.hpp"

namespace jointd {
namespace {

std::string printf_text(const char* format, double value) {
  char text[400];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

std::vector<std::string> cells_of(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

std::vector<double> awkward_values() {
  std::vector<double> values{0.0,
                             -0.0,
                             1.0,
                             -1.0,
                             0.5,
                             0.0001,
                             0.00001,
                             0.000099999951,
                             999999.5,
                             9999995.0,
                             123456.5,
                             1e100,
                             -1e-300,
                             std::numeric_limits<double>::denorm_min(),
                             std::numeric_limits<double>::max(),
                             std::numeric_limits<double>::lowest(),
                             std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::quiet_NaN(),
                             -std::numeric_limits<double>::quiet_NaN(),
                             0.125,
                             2.5e-5,
                             0.0005,
                             0.00049999999999999999,
                             1.0005,
                             1.00005,
                             0.35};
  std::mt19937_64 random(23);
  std::uniform_real_distribution<double> exponent(-12, 12);
  std::uniform_real_distribution<double> mantissa(-1, 1);
  for (int i = 0; i < 4000; ++i)
    values.push_back(mantissa(random) * std::pow(10.0, exponent(random)));
  return values;
}

TEST(TelemetryCsv, EveryCellIsPrintfsText) {
  const auto file = std::filesystem::temp_directory_path() / "jointd_telemetry_csv_test.csv";
  std::vector<core::JointStack> joints(1);
  joints[0].info.name = "knee";
  hal::FootInfo foot;
  foot.name = "l_foot";
  foot.cells = 2;
  const std::vector<hal::FootInfo> feet{foot};
  const std::vector<double> values = awkward_values();
  std::vector<core::TelemetryRow> rows;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double v = values[i];
    const double w = values[(i * 7 + 3) % values.size()];
    core::TelemetryRow row;
    row.time = v;
    row.phase = w;
    row.joint_count = 1;
    row.joints[0] = core::JointSample{v, w, -v, w * 0.5, v * 3};
    row.foot_count = 1;
    row.feet[0].valid = i % 5 != 0;  // an invalid reading is an empty cell
    row.feet[0].force = {v, w};
    row.balance_valid = i % 7 != 0;
    row.cop = {v, w};
    row.margin = -w;
    rows.push_back(row);
  }
  {
    app::TelemetryCsv csv(file, joints, feet, true);
    for (const core::TelemetryRow& row : rows) csv.write(row);
  }
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(cells_of(line).size(), 2u + 6u + 2u + 3u) << line;
  for (const core::TelemetryRow& row : rows) {
    ASSERT_TRUE(std::getline(in, line));
    std::vector<std::string> expected{printf_text("%.3f", row.time),
                                      printf_text("%.4f", row.phase)};
    for (const double value : core::joint_sample_values(row.joints[0])) {
      expected.push_back(printf_text("%.6g", value));
    }
    for (int c = 0; c < 2; ++c) {
      expected.push_back(row.feet[0].valid ? printf_text("%.6g", row.feet[0].force[c]) : "");
    }
    for (const double mm : {row.cop.x * 1e3, row.cop.y * 1e3, row.margin * 1e3}) {
      expected.push_back(row.balance_valid ? printf_text("%.2f", mm) : "");
    }
    EXPECT_EQ(cells_of(line), expected) << line;
  }
  EXPECT_FALSE(std::getline(in, line));
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace jointd
