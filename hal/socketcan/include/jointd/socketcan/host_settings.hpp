// The host's settings, `hal.socketcan` (socketcan_backend.hpp shows the section), declared once:
// the members' initialisers are the defaults, fields() the keys, ranges, units and docs. Two rules
// depend on `hal.period_s` and are checked when read: reply_timeout_s defaults to
// min(0.0015, period_s) and arm_timeout_s is at least period_s; and, checked against the
// board map (check_exchange_fits), the worst-case reply deadline must fit the period.
#pragma once

#include <jointd/hal/joint_map.hpp>
#include <jointd/settings/config_source.hpp>
#include <jointd/settings/fields.hpp>
#include <jointd/socketcan/host_safety.hpp>

#include <cstdint>
#include <string>
#include <tuple>
#include <vector>

namespace jointd::socketcan {

// One foot sensor board, an entry of `hal.socketcan.feet` (docs/can-protocol.md, "Foot forces"):
// the foot it reads, its number on the bus and, read by hand (kFootCellsKey), its cells.
struct FootBoardSettings {
  std::string name;
  std::string link;
  std::uint32_t board = 0;

  static constexpr auto fields() {
    using S = FootBoardSettings;
    return std::tuple{
        settings::text("name", &S::name, "the foot, as telemetry and reports name it (l_foot)"),
        settings::text("link", &S::link,
                       "the URDF link the cells sit on (default: the name); their positions are "
                       "in its frame"),
        settings::number("board", &S::board, 0, 15, "",
                         "the sensor board's number: its frames carry identifier 0x300 + board"),
    };
  }
};

inline constexpr settings::ExtraKey kFootCellsKey{
    "cells", "list of 1 to 4 [x, y, z] (m)", "",
    "the load cells' positions in the link's frame, in the order of the frame's cells"};
inline constexpr settings::ExtraKey kFeetKey{
    "feet", "list of maps", "[] (none)",
    "the foot sensor boards (hal.socketcan.feet[] below); a foot whose frame is not in by the "
    "reply deadline reads invalid for that tick"};

// A declared foot sensor board, as the host uses it.
struct FootBoard {
  std::uint8_t board = 0;
  hal::FootInfo info;  // cell_limit: the protocol's full scale
};

struct HostSettings {
  std::string interface;        // socketcan only
  std::vector<FootBoard> feet;  // read by hand: kFeetKey
  std::uint32_t bitrate = 1'000'000;
  double reply_timeout_s = 0.0015;
  double reply_margin_s = 0.0005;
  std::uint32_t stale_limit_ticks = 1;
  double velocity_filter = 0.5;
  std::uint32_t diagnostics_every_ticks = 4;
  std::uint32_t resync_ticks = 3;
  std::uint32_t max_rearms = 3;
  double rearm_window_s = 60;
  double arm_timeout_s = 0.5;
  double max_joint_speed_rad_s = 20;
  double position_tolerance_rad = 0.1;
  std::uint32_t foot_silent_limit_ticks = 3;

  static constexpr auto fields() {
    using S = HostSettings;
    return std::tuple{
        settings::text("interface", &S::interface,
                       "the CAN interface (socketcan: required; can_sim: not allowed)"),
        settings::number("bitrate", &S::bitrate, 10'000, 1'000'000, "bit/s",
                         "the bus's bit rate, for the reply deadline (as set with ip link)"),
        settings::number("reply_timeout_s", &S::reply_timeout_s, 1e-5, 1.0, "s",
                         "shortest wait for the status replies after the command frames "
                         "(default min(0.0015, period_s); beyond the period the loop overruns)"),
        settings::number("reply_margin_s", &S::reply_margin_s, 0.0, 0.1, "s",
                         "the deadline is the exchange's worst-case bus time plus this (the "
                         "boards' turnaround, the host's wake-up), if longer than reply_timeout_s"),
        settings::number("stale_limit_ticks", &S::stale_limit_ticks, 1, 1000, "ticks",
                         "missed deadlines in a row that make a board lost: every joint safe"),
        settings::number("velocity_filter", &S::velocity_filter, 0.0, 1.0, "",
                         "gain k above 0 of v += k (dq/dt - v) per fresh sample, as the boards"),
        settings::number("diagnostics_every_ticks", &S::diagnostics_every_ticks, 1, 1000, "ticks",
                         "one board page's currents and fault bits asked this often"),
        settings::number("resync_ticks", &S::resync_ticks, 1, 1000, "ticks",
                         "clean exchanges in a row before arming or re-arming"),
        settings::number("max_rearms", &S::max_rearms, 0, kMaxRearmsLimit, "",
                         "automatic re-arms after faults within rearm_window_s; one more fault "
                         "latches: disarmed until an operator arms (0: every fault latches)"),
        settings::number("rearm_window_s", &S::rearm_window_s, 0.0, 86400.0, "s",
                         "the sliding window max_rearms counts in"),
        settings::number("arm_timeout_s", &S::arm_timeout_s, 1e-4, 60.0, "s",
                         "an arming gives up after this long (at least period_s)"),
        settings::number("max_joint_speed_rad_s", &S::max_joint_speed_rad_s, 0.1, 1000.0, "rad/s",
                         "a position further from the last than this speed allows (plus "
                         "position_tolerance_rad) is implausible: that joint invalid"),
        settings::number("position_tolerance_rad", &S::position_tolerance_rad, 0.0, 1.0, "rad",
                         "a position this far outside the joint's range is still accepted"),
        settings::number("foot_silent_limit_ticks", &S::foot_silent_limit_ticks, 1, 1000, "ticks",
                         "exchanges in a row without a word from a foot sensor board after which "
                         "the host no longer waits for its frame (taken if it comes with the "
                         "statuses); waited for again once the board is heard"),
    };
  }
};

// The worst-case bus time (s) of one exchange at `bitrate`: a command and a status frame per
// board page, a diagnostics reply when one is asked, a foot forces frame per foot sensor board,
// and a heartbeat per board that may take the bus first (a frame on the wire is never
// pre-empted) — each at its worst-case bit count with stuff bits (can::worst_case_frame_bits).
double exchange_bus_time_s(const hal::HalConfig& hal, std::uint32_t bitrate, bool diagnostics,
                           std::size_t foot_boards) noexcept;
// The reply deadline, after the command frames are queued: the longer of reply_timeout_s and the
// exchange's bus time plus reply_margin_s.
double reply_deadline_s(const HostSettings& settings, const hal::HalConfig& hal,
                        bool diagnostics) noexcept;

// Reads `hal.socketcan` (every key optional but `interface`, required `with_interface` and not
// allowed without).
HostSettings parse_host_settings(const settings::ConfigSource& source, bool with_interface);
// Refuses (settings::ConfigError at `bitrate`) an exchange whose worst-case bus time plus
// reply_margin_s is not shorter than the period: the loop would overrun whenever a board is silent.
void check_exchange_fits(const settings::ConfigSource& source, const HostSettings& settings,
                         const hal::HalConfig& hal);

}  // namespace jointd::socketcan
