// The daemon's log under systemd: each line to the journal with its priority (spdlog's levels as
// syslog's, so `journalctl -u jointd -p warning` shows warnings and worse only) and, where the
// line names them, the joint and the board it is about as fields of their own: JOINT= for
// "joint NAME: ..." or "joint 'NAME'", BOARD= for "board N ..." — the subjects the daemon's
// messages start their clauses with (`journalctl -u jointd JOINT=l_knee_pitch`).
#pragma once

#include <spdlog/sinks/base_sink.h>

#include <memory>
#include <mutex>
#include <string>
#include <string_view>

namespace jointd::app {

struct JournalFields {
  std::string joint;  // empty: the line names no joint
  std::string board;
};

// The joint and board `message` is about.
JournalFields journal_fields(std::string_view message);

// The sink; SYSLOG_IDENTIFIER=jointd.
std::shared_ptr<spdlog::sinks::sink> make_journal_sink();

}  // namespace jointd::app
