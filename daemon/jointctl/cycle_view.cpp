#include "cycle_view.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace jointd::jointctl {

namespace {

constexpr std::size_t kPerRow = 3;
constexpr std::size_t kNameWidth = 17;  // GuRoo's longest, l_shoulder_pitch, and a space

std::string margin_text(const nlohmann::json& cycle) {
  if (!cycle.contains("balance")) return "-";
  return fmt::format("{:.1f}", cycle["balance"].value("min_margin_mm", 0.0));
}

std::string rms_text(const nlohmann::json& cycle, const std::string& joint) {
  const nlohmann::json& rms = cycle["rms_deg"];
  return rms.contains(joint) ? fmt::format("{:.4f}", rms[joint].get<double>()) : "-";
}

}  // namespace

CycleView::CycleView(std::vector<std::string> joints, bool terminal)
    : joints_(std::move(joints)), terminal_(terminal) {}

std::string CycleView::render(const nlohmann::json& cycle) {
  const std::string note = restart_note(cycle);
  if (!terminal_) return (note.empty() ? "" : "# " + note + "\n") + line(cycle);
  std::string text;
  // Back to the table's first line and clear from there: the new one replaces it. A note goes
  // above it and stays.
  if (drawn_lines_ > 0) text = fmt::format("\x1b[{}F\x1b[J", drawn_lines_);
  if (!note.empty()) text += note + "\n";
  const std::string drawn = table(cycle);
  drawn_lines_ = static_cast<std::size_t>(std::count(drawn.begin(), drawn.end(), '\n'));
  return text + drawn;
}

std::string CycleView::restart_note(const nlohmann::json& cycle) {
  const std::string motion = cycle.value("motion", std::string("?"));
  const std::uint64_t number = cycle["cycle"].get<std::uint64_t>();
  std::string note;
  if (!last_motion_.empty() && motion != last_motion_) {
    note = fmt::format("motion switch: {} -> {} after {}'s cycle {}; {}'s cycles count from 0",
                       last_motion_, motion, last_motion_, last_cycle_, motion);
  } else if (!last_motion_.empty() && number <= last_cycle_) {
    note = fmt::format("{} started again after its cycle {}; its cycles count from 0", motion,
                       last_cycle_);
  }
  last_motion_ = motion;
  last_cycle_ = number;
  return note;
}

std::string CycleView::table(const nlohmann::json& cycle) const {
  std::string text =
      fmt::format("motion {}  cycle {}  at {:.2f} s  drives {}  balance margin {} mm\n",
                  cycle.value("motion", std::string("?")), cycle["cycle"].get<std::uint64_t>(),
                  cycle["end_time_s"].get<double>(), cycle.value("drives", std::string("?")),
                  margin_text(cycle));
  text += "RMS tracking error of the cycle per joint [deg]\n";
  for (std::size_t j = 0; j < joints_.size(); j += kPerRow) {
    std::string row;
    for (std::size_t k = j; k < std::min(j + kPerRow, joints_.size()); ++k) {
      row += fmt::format("  {:<{}}{:>8}", joints_[k], kNameWidth, rms_text(cycle, joints_[k]));
    }
    text += row + "\n";
  }
  if (cycle.contains("balance")) {
    const nlohmann::json& b = cycle["balance"];
    text += fmt::format("balance: CoP excursion {:.1f} mm, near the edge {:.2f} s\n",
                        b.value("cop_excursion_mm", 0.0), b.value("near_edge_s", 0.0));
  }
  return text;
}

std::string CycleView::line(const nlohmann::json& cycle) {
  std::string text;
  if (!header_written_) {
    text = "motion cycle time_s drives margin_mm";
    for (const std::string& joint : joints_) text += fmt::format(" {}_deg", joint);
    text += "\n";
    header_written_ = true;
  }
  text += fmt::format("{} {} {:.2f} {} {}", cycle.value("motion", std::string("?")),
                      cycle["cycle"].get<std::uint64_t>(), cycle["end_time_s"].get<double>(),
                      cycle.value("drives", std::string("?")), margin_text(cycle));
  for (const std::string& joint : joints_) text += fmt::format(" {}", rms_text(cycle, joint));
  return text + "\n";
}

}  // namespace jointd::jointctl
