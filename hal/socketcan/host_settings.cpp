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
  std::vector<std::string_view> keys = settings::declared_keys<HostSettings>({});
  if (!with_interface) std::erase(keys, std::string_view("interface"));
  return keys;
}

}  // namespace

double exchange_bus_time_s(const hal::HalConfig& hal, std::uint32_t bitrate,
                           bool diagnostics) noexcept {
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
      static_cast<unsigned>(hal.boards) * can::worst_case_frame_bits(can::kHeartbeatLength);
  return static_cast<double>(bits) / bitrate;
}

double reply_deadline_s(const HostSettings& settings, const hal::HalConfig& hal,
                        bool diagnostics) noexcept {
  return std::max(
      settings.reply_timeout_s,
      exchange_bus_time_s(hal, settings.bitrate, diagnostics) + settings.reply_margin_s);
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
  settings::read_fields(section, s);
  if (s.velocity_filter <= 0) section["velocity_filter"].fail("expected a filter gain above 0");
  return s;
}

void check_exchange_fits(const settings::ConfigSource& source, const HostSettings& settings,
                         const hal::HalConfig& hal) {
  // reply_timeout_s may be set beyond the period on purpose (its doc says what it costs); the
  // bus time and margin are what the bit rate makes of the board map.
  const double bus = exchange_bus_time_s(hal, settings.bitrate, true);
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
