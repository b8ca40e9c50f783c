// `jointd --record FILE.mcap`: the live view's channels written to an MCAP file (McapWriter).
// Every channel of channels() gets its schema and channel at the start, so the file holds the
// same topics as the WebSocket server advertises; record() takes the same encoded JSON the server
// gets. Log times are the loop's time of the sample in ns (simulated time in lockstep, so a
// lockstep run's file is the same every time); publish time is the log time.
//
// Main thread only, never the RT thread: it allocates, writes the file and throws McapWriteError
// (naming the file) from every call.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

#include "live/channels.hpp"
#include "live/mcap_writer.hpp"

namespace jointd::live {

class Recorder {
 public:
  Recorder(std::filesystem::path path, const std::vector<ChannelDescriptor>& channels);

  // One message on channels()[channel], at the loop's time `loop_time_s`.
  void record(std::uint32_t channel, double loop_time_s, std::string_view payload);
  // The summary and footer written, the file closed; once only.
  void close() { writer_.close(); }

  const std::filesystem::path& path() const noexcept { return writer_.path(); }

 private:
  McapWriter writer_;
  std::vector<std::uint16_t> channel_ids_;  // the file's id of each channels() entry
  std::vector<std::uint32_t> sequences_;    // the next sequence number per channel
};

}  // namespace jointd::live
