// The host's settings, `hal.socketcan` (socketcan_backend.hpp shows the section), declared once:
// the members' initialisers are the defaults, fields() the keys, ranges, units and docs. Two rules
// depend on `hal.period_s` and are checked when read: reply_timeout_s defaults to
// min(0.0015, period_s) and arm_timeout_s is at least period_s.
#pragma once

#include <jointd/settings/config_source.hpp>
#include <jointd/settings/fields.hpp>

#include <cstdint>
#include <string>
#include <tuple>

namespace jointd::socketcan {

struct HostSettings {
  std::string interface;  // socketcan only
  double reply_timeout_s = 0.0015;
  std::uint32_t stale_limit_ticks = 1;
  double velocity_filter = 0.5;
  std::uint32_t diagnostics_every_ticks = 4;
  std::uint32_t resync_ticks = 3;
  bool auto_rearm = true;
  double arm_timeout_s = 0.5;

  static constexpr auto fields() {
    using S = HostSettings;
    return std::tuple{
        settings::text("interface", &S::interface,
                       "the CAN interface (socketcan: required; can_sim: not allowed)"),
        settings::number("reply_timeout_s", &S::reply_timeout_s, 1e-5, 1.0, "s",
                         "wait for the status replies after the command frames "
                         "(default min(0.0015, period_s); beyond the period the loop overruns)"),
        settings::number("stale_limit_ticks", &S::stale_limit_ticks, 1, 1000, "ticks",
                         "missed deadlines in a row that make a board lost: every joint safe"),
        settings::number("velocity_filter", &S::velocity_filter, 0.0, 1.0, "",
                         "gain k above 0 of v += k (dq/dt - v) per fresh sample, as the boards"),
        settings::number("diagnostics_every_ticks", &S::diagnostics_every_ticks, 1, 1000, "ticks",
                         "one board page's currents and fault bits asked this often"),
        settings::number("resync_ticks", &S::resync_ticks, 1, 1000, "ticks",
                         "clean exchanges in a row before arming or re-arming"),
        settings::flag("auto_rearm", &S::auto_rearm,
                       "re-arm after a recovery; false: stay disarmed until arm()"),
        settings::number("arm_timeout_s", &S::arm_timeout_s, 1e-4, 60.0, "s",
                         "arm() gives up after this long (at least period_s)"),
    };
  }
};

// Reads `hal.socketcan` (every key optional but `interface`, required `with_interface` and not
// allowed without).
HostSettings parse_host_settings(const settings::ConfigSource& source, bool with_interface);

}  // namespace jointd::socketcan
