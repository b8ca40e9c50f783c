// What `jointctl watch` prints of each motion cycle: on a terminal a table that fits 100 columns,
// redrawn in place — the motion's name and cycle, the time, the drives, the balance margin, then
// every joint's RMS tracking error in body order (the HAL's: legs, spine, arms), three a row —
// and, piped, a header line of columns with their units, then one line per cycle. Cycles are
// counted per motion, as the daemon counts them (from 0 at each start or switch): where the count
// starts again, a line says so (piped, as a `#` comment), and on a terminal it stays above the
// table.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace jointd::jointctl {

class CycleView {
 public:
  // `joints` in body order (joints.list's); `terminal` when stdout is one.
  CycleView(std::vector<std::string> joints, bool terminal);
  // The text for one `cycle` notification's params.
  std::string render(const nlohmann::json& cycle);

  static constexpr std::size_t kColumns = 100;

 private:
  std::string table(const nlohmann::json& cycle) const;
  std::string line(const nlohmann::json& cycle);
  // "motion switch: crouch -> wave after crouch's cycle 4; ..." where the count starts again,
  // else "".
  std::string restart_note(const nlohmann::json& cycle);

  std::vector<std::string> joints_;
  bool terminal_;
  std::size_t drawn_lines_ = 0;  // of the table on screen, to redraw over
  bool header_written_ = false;
  std::string last_motion_;  // of the cycle before; "" before the first
  std::uint64_t last_cycle_ = 0;
};

}  // namespace jointd::jointctl
