#include <jointd/hal/backend.hpp>

#include <chrono>
#include <thread>

namespace jointd::hal {

bool arm_now(Backend& backend, std::string& why_not) {
  backend.request_arm();
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(backend.period()));
  auto next = std::chrono::steady_clock::now();
  while (backend.drives() == Drives::kArming) {
    backend.write(CommandFrame{});
    if (backend.drives_hardware()) std::this_thread::sleep_until(next += period);
  }
  if (backend.drives() == Drives::kArmed) return true;
  why_not = backend.arming_refusal();
  return false;
}

void disarm_now(Backend& backend) noexcept {
  backend.request_disarm();
  backend.write(CommandFrame{});
}

}  // namespace jointd::hal
