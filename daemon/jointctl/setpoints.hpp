// `jointctl setpoints send`: streams set-points from a file or stdin, one JSON object of joints a
// line (`{"l_knee_pitch": 0.31, "l_hip_pitch": [-0.12, 0.4]}`, rad and rad/s as setpoints.send
// takes them), a line every `period` — the trajectory tick's, by default, so the loop takes each.
#pragma once

#include <chrono>
#include <istream>

#include "client.hpp"

namespace jointd::jointctl {

struct StreamOutcome {
  std::size_t sent = 0;
  std::size_t refused = 0;
  std::string first_refusal;  // the daemon's message, with its line
};

// Each line as a setpoints.send answered by the daemon (so a refusal is reported with its line);
// blank lines and lines starting with '#' are skipped. Throws Unreachable.
StreamOutcome send_setpoints(Client& client, std::istream& lines, std::chrono::nanoseconds period);

}  // namespace jointd::jointctl
