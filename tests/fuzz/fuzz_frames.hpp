// Fuzz input as CAN frames: 13 bytes each, the identifier word (little-endian, with its flag
// bits), the length byte as sent (any value: parsers must cope with a bad one) and 8 data bytes.
#pragma once

#include <linux/can.h>

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace jointd::fuzz {

inline constexpr std::size_t kFrameBytes = 13;

inline can_frame frame_at(const std::uint8_t* bytes) {
  can_frame frame{};
  frame.can_id = static_cast<canid_t>(bytes[0] | bytes[1] << 8 | bytes[2] << 16 |
                                      static_cast<std::uint32_t>(bytes[3]) << 24);
  frame.len = bytes[4];
  std::memcpy(frame.data, bytes + 5, 8);
  return frame;
}

}  // namespace jointd::fuzz
