#include <jointd/can/codec.hpp>
#include <jointd/settings/read_fields.hpp>
#include <jointd/socketcan/host_settings.hpp>

#include <cstdio>

#include <algorithm>
#include <string_view>
#include <vector>

namespace jointd::socketcan {

namespace {

static_assert(settings::has_field<HostSettings>("interface"));

std::vector<std::string_view> allowed_keys(bool with_interface) {
  std::vector<std::string_view> keys = settings::declared_keys<HostSettings>({kFeetKey.key});
  if (!with_interface) std::erase(keys, std::string_view("interface"));
  return keys;
}

std::vector<FootBoard> parse_feet(const settings::ConfigReader& list) {
  std::vector<FootBoard> feet;
  if (!list.defined()) return feet;
  list.require_sequence();
  for (std::size_t i = 0; i < list.size(); ++i) {
    const settings::ConfigReader entry = list[i];
    entry.require_map();
    FootBoardSettings declared;
    settings::read_fields(entry, declared, {kFootCellsKey.key});
    if (declared.name.empty()) entry["name"].fail("expected the foot's name");
    for (const FootBoard& other : feet) {
      if (other.info.name == declared.name) entry["name"].fail("a second foot of this name");
      if (other.board == declared.board) entry["board"].fail("a second foot on this board");
    }
    const settings::ConfigReader cells = entry[kFootCellsKey.key];
    cells.require_sequence();
    if (cells.size() == 0 || cells.size() > can::kFootCellsPerFrame) {
      cells.fail("expected 1 to 4 cells (one foot forces frame)");
    }
    FootBoard foot;
    foot.board = static_cast<std::uint8_t>(declared.board);
    foot.info.name = declared.name;
    foot.info.link = declared.link.empty() ? declared.name : declared.link;
    foot.info.cells = cells.size();
    foot.info.cell_limit = can::kFootForceMax * can::kNewtonsPerCount;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::vector<double> xyz = cells[c].numbers(3, -10.0, 10.0);
      foot.info.cell_position[c] = {xyz[0], xyz[1], xyz[2]};
    }
    feet.push_back(std::move(foot));
  }
  return feet;
}

}  // namespace

double exchange_bus_time_s(const hal::HalConfig& hal, std::uint32_t bitrate, bool diagnostics,
                           std::size_t foot_boards) noexcept {
  std::vector<bool> servo(hal.boards, false);
  for (const hal::JointInfo& joint : hal.joints)
    servo[joint.board] = servo[joint.board] || joint.actuator == hal::ActuatorKind::kServo;
  unsigned pages = 0;
  for (bool is_servo : servo)
    pages += static_cast<unsigned>(
        can::page_count(is_servo ? can::BoardKind::kServo : can::BoardKind::kDcMotor));
  const unsigned frame = can::worst_case_frame_bits(8);
  const unsigned bits =
      2 * pages * frame + (diagnostics ? frame : 0) +
      static_cast<unsigned>(foot_boards) * can::worst_case_frame_bits(can::kFootForcesLength) +
      static_cast<unsigned>(hal.boards) * can::worst_case_frame_bits(can::kHeartbeatLength);
  return static_cast<double>(bits) / bitrate;
}

double reply_deadline_s(const HostSettings& settings, const hal::HalConfig& hal,
                        bool diagnostics) noexcept {
  return std::max(settings.reply_timeout_s,
                  exchange_bus_time_s(hal, settings.bitrate, diagnostics, settings.feet.size()) +
                      settings.reply_margin_s);
}

HostSettings parse_host_settings(const settings::ConfigSource& source, bool with_interface) {
  const settings::ConfigReader section = settings::ConfigReader(source)["socketcan"];
  const double period = settings::ConfigReader(source)["period_s"].number(1e-4, 1.0);
  // The socketcan backend needs the section (for its interface); can_sim may leave it out.
  if (with_interface || section.defined()) section.allow_only(allowed_keys(with_interface));
  if (with_interface && section["interface"].text().empty())
    section["interface"].fail("expected a CAN interface name, found ''");
  // The rules of the period, before the declared ranges so their message names the period.
  section["arm_timeout_s"].number_or(period, period, 60.0);
  HostSettings s;
  s.reply_timeout_s = std::min(s.reply_timeout_s, period);
  settings::read_fields(section, s, {kFeetKey.key});
  s.feet = parse_feet(section[kFeetKey.key]);
  if (s.velocity_filter <= 0) section["velocity_filter"].fail("expected a filter gain above 0");
  return s;
}

void check_exchange_fits(const settings::ConfigSource& source, const HostSettings& settings,
                         const hal::HalConfig& hal) {
  // reply_timeout_s may be set beyond the period on purpose (its doc says what it costs); the
  // bus time and margin are what the bit rate makes of the board map.
  const double bus = exchange_bus_time_s(hal, settings.bitrate, true, settings.feet.size());
  if (bus + settings.reply_margin_s < hal.period_s) return;
  const settings::ConfigReader section = settings::ConfigReader(source)["socketcan"];
  char why[200];
  std::snprintf(why, sizeof why,
                "the worst-case exchange takes %.3f ms of bus time at %u bit/s, %.3f ms with "
                "reply_margin_s: not less than the period (%.3f ms)",
                1e3 * bus, settings.bitrate, 1e3 * (bus + settings.reply_margin_s),
                1e3 * hal.period_s);
  (section["bitrate"].defined() ? section["bitrate"] : section).fail(why);
}

}  // namespace jointd::socketcan
