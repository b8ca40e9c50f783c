// Writes an MCAP file the way a recording would — several channels, thousands of JSON messages
// over several chunks, a schema and channel added after the first chunks, a channel with no
// schema — and, beside it, what it wrote as JSON, for the format authors' reader to compare
// (mcap-reader/check_recording.js).
//
//   write_sample_mcap OUT.mcap EXPECTED.json
#include <cstdint>
#include <fstream>
#include <iostream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "live/mcap_writer.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: write_sample_mcap OUT.mcap EXPECTED.json\n";
    return 2;
  }
  constexpr std::size_t kChunkSize = 32 * 1024;
  constexpr int kTicks = 2000;
  constexpr std::uint64_t kTickNs = 4'000'000;  // 250 Hz

  nlohmann::json expected = {{"schemas", nlohmann::json::array()},
                             {"channels", nlohmann::json::array()},
                             {"messages", nlohmann::json::array()}};
  jointd::live::McapWriter writer(argv[1], kChunkSize);
  const auto add_schema = [&](const std::string& name, const std::string& data) {
    const auto id = writer.add_schema(name, "jsonschema", data);
    expected["schemas"].push_back(
        {{"id", id}, {"name", name}, {"encoding", "jsonschema"}, {"data", data}});
    return id;
  };
  const auto add_channel = [&](const std::string& topic, std::uint16_t schema_id,
                               const std::map<std::string, std::string>& metadata) {
    const auto id = writer.add_channel(topic, schema_id, "json", metadata);
    expected["channels"].push_back({{"id", id},
                                    {"topic", topic},
                                    {"schemaId", schema_id},
                                    {"messageEncoding", "json"},
                                    {"metadata", metadata}});
    return id;
  };
  const auto write = [&](std::uint16_t channel, std::uint32_t sequence, std::uint64_t t,
                         const nlohmann::json& body) {
    const std::string payload = body.dump();
    writer.write(channel, sequence, t, t, payload);
    expected["messages"].push_back({{"channel", channel},
                                    {"sequence", sequence},
                                    {"logTime", std::to_string(t)},
                                    {"data", payload}});
  };

  const auto joint_schema = add_schema(
      "jointd.JointState",
      R"({"type":"object","properties":{"joint":{"type":"string"},"q":{"type":"number"},)"
      R"("q_des":{"type":"number"}}})");
  const auto left = add_channel("/joints/l_knee_pitch", joint_schema, {{"joint", "l_knee_pitch"}});
  const auto right = add_channel("/joints/r_knee_pitch", joint_schema, {});
  const auto events = add_channel("/events", 0, {{"note", "no schema"}});
  std::uint16_t cycle = 0;
  for (int tick = 0; tick < kTicks; ++tick) {
    const std::uint64_t t = 1'700'000'000'000'000'000ULL + tick * kTickNs;
    const auto sequence = static_cast<std::uint32_t>(tick);
    write(left, sequence, t, {{"joint", "l_knee_pitch"}, {"q", 0.001 * tick}, {"q_des", 0.5}});
    write(right, sequence, t, {{"joint", "r_knee_pitch"}, {"q", -0.001 * tick}, {"q_des", -0.5}});
    if (tick % 100 == 0)
      write(events, sequence / 100, t, {{"event", fmt::format("tick {}", tick)}});
    if (tick == kTicks / 2) {  // well after the first chunks went out
      const auto cycle_schema = add_schema(
          "jointd.CycleError", R"({"type":"object","properties":{"rms":{"type":"number"}}})");
      cycle = add_channel("/cycle/error", cycle_schema, {});
    }
    if (cycle != 0 && tick % 50 == 0) write(cycle, sequence / 50, t, {{"rms", 0.01 * tick}});
  }
  writer.close();
  std::ofstream(argv[2]) << expected.dump(1) << '\n';
  return 0;
}
