#include "setpoints.hpp"

#include <fmt/format.h>

#include <string>
#include <thread>

namespace jointd::jointctl {

StreamOutcome send_setpoints(Client& client, std::istream& lines, std::chrono::nanoseconds period) {
  StreamOutcome outcome;
  auto next = std::chrono::steady_clock::now();
  std::size_t number = 0;
  for (std::string line; std::getline(lines, line);) {
    ++number;
    if (line.empty() || line.front() == '#') continue;
    const nlohmann::json joints = nlohmann::json::parse(line, nullptr, false);
    std::string refusal;
    if (joints.is_discarded() || !joints.is_object()) {
      refusal = "not a JSON object of joints";
    } else {
      std::this_thread::sleep_until(next);
      next += period;
      const nlohmann::json response = client.call("setpoints.send", {{"joints", joints}});
      if (!response.contains("error")) {
        ++outcome.sent;
        continue;
      }
      refusal = response["error"].value("message", std::string("?"));
    }
    if (outcome.refused++ == 0) outcome.first_refusal = fmt::format("line {}: {}", number, refusal);
  }
  return outcome;
}

}  // namespace jointd::jointctl
