#include "live/recorder.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace jointd::live {

Recorder::Recorder(std::filesystem::path path, const std::vector<ChannelDescriptor>& channels)
    : writer_(std::move(path)), sequences_(channels.size(), 0) {
  for (const ChannelDescriptor& channel : channels) {
    const std::uint16_t schema =
        writer_.add_schema(channel.schema_name, "jsonschema", channel.schema);
    channel_ids_.push_back(writer_.add_channel(channel.topic, schema, "json"));
  }
}

void Recorder::record(std::uint32_t channel, double loop_time_s, std::string_view payload) {
  const auto log_time = static_cast<std::uint64_t>(std::llround(std::max(loop_time_s, 0.0) * 1e9));
  writer_.write(channel_ids_.at(channel), sequences_.at(channel)++, log_time, log_time, payload);
}

}  // namespace jointd::live
