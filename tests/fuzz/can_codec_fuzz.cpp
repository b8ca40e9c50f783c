// Every frame through every parser. What a parser accepts must encode back to the very same frame
// (so nothing is silently reinterpreted), and whatever it refuses must not crash.
#include <jointd/can/codec.hpp>

#include <cstdlib>
#include <cstring>

#include "fuzz_frames.hpp"

namespace {

bool same(const can_frame& a, const can_frame& b) {
  return a.can_id == b.can_id && a.len == b.len && std::memcmp(a.data, b.data, a.len) == 0;
}

void check(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace jointd::can;
  for (std::size_t at = 0; at + jointd::fuzz::kFrameBytes <= size;
       at += jointd::fuzz::kFrameBytes) {
    const can_frame frame = jointd::fuzz::frame_at(data + at);
    const Address kind = classify(frame);
    Address where;
    Command command;
    if (decode_command(frame, where, command)) {
      check(kind.kind == MessageKind::kCommand && where.board == kind.board);
      check(same(encode_command(where.board, where.page, command), frame));
    }
    Status status;
    if (decode_status(frame, where, status)) {
      check(kind.kind == MessageKind::kStatus);
      check(same(encode_status(where.board, where.page, status), frame));
      for (std::int32_t raw : status.raw_position) {
        check(raw >= kPositionSentinel && raw <= kPositionMax);
      }
    }
    Diagnostics diagnostics;
    if (decode_diagnostics(frame, where, diagnostics)) {
      check(same(encode_diagnostics(where.board, where.page, diagnostics), frame));
    }
    Heartbeat heartbeat;
    if (decode_heartbeat(frame, where, heartbeat)) {
      check(same(encode_heartbeat(where.board, heartbeat), frame));
    }
    FootForces forces;
    if (decode_foot_forces(frame, where, forces)) {
      check(kind.kind == MessageKind::kFootForces && where.board == kind.board);
      check(same(encode_foot_forces(where.board, forces), frame));
      for (std::uint16_t raw : forces.raw) check(raw <= kFootForceSentinel);
    }
    ErrorReport report;
    if (decode_error(frame, report)) check(kind.kind == MessageKind::kError);
  }
  return 0;
}
