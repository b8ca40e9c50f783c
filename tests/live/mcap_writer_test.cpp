// The MCAP writer's bytes checked by hand against the spec (https://mcap.dev/spec); the format
// authors' reader checks whole recordings in mcap-reader/check_recording.js.
#include "live/mcap_writer.hpp"

#include <gtest/gtest.h>

#include <sys/resource.h>

#include <cerrno>
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace {

using jointd::live::crc32;
using jointd::live::McapWriteError;
using jointd::live::McapWriter;

const std::string kMagic = "\x89MCAP0\r\n";

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::path(testing::TempDir()) / name;
}

std::string read_all(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::uint64_t le(const std::string& bytes, std::size_t at, int width) {
  std::uint64_t v = 0;
  for (int i = width - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
  return v;
}

std::uint32_t crc_of(const std::string& bytes, std::size_t from, std::size_t to) {
  return crc32(std::as_bytes(std::span(bytes).subspan(from, to - from)));
}

struct Record {
  std::uint8_t opcode;
  std::size_t offset;  // of the opcode
  std::string content;
};

// The top-level records between the magics.
std::vector<Record> records_of(const std::string& file) {
  std::vector<Record> records;
  std::size_t at = kMagic.size();
  while (at + 9 <= file.size() - kMagic.size()) {
    const auto length = le(file, at + 1, 8);
    records.push_back({static_cast<std::uint8_t>(file[at]), at, file.substr(at + 9, length)});
    at += 9 + length;
  }
  EXPECT_EQ(at, file.size() - kMagic.size()) << "records overrun the closing magic";
  return records;
}

TEST(McapCrc32, MatchesTheCheckValueAndRunsAcrossCalls) {
  const std::string check = "123456789";
  EXPECT_EQ(crc_of(check, 0, check.size()), 0xCBF43926U);  // CRC-32/ISO-HDLC check value
  EXPECT_EQ(crc32(std::as_bytes(std::span(check).subspan(4)), crc_of(check, 0, 4)), 0xCBF43926U);
  EXPECT_EQ(crc_of(check, 0, 0), 0U);
}

TEST(McapWriter, EmptyFileIsMagicHeaderDataEndStatisticsOffsetFooterMagic) {
  const auto path = temp_file("empty.mcap");
  McapWriter(path).close();
  const std::string file = read_all(path);
  ASSERT_GE(file.size(), 2 * kMagic.size());
  EXPECT_EQ(file.substr(0, 8), kMagic);
  EXPECT_EQ(file.substr(file.size() - 8), kMagic);

  const auto records = records_of(file);
  ASSERT_EQ(records.size(), 5U);
  EXPECT_EQ(records[0].opcode, 0x01);  // Header: profile "", library "jointd"
  EXPECT_EQ(records[0].content, std::string("\0\0\0\0\6\0\0\0jointd", 14));
  EXPECT_EQ(records[1].opcode, 0x0F);  // Data End: CRC of every byte before it
  EXPECT_EQ(le(records[1].content, 0, 4), crc_of(file, 0, records[1].offset));
  EXPECT_EQ(records[2].opcode, 0x0B);  // Statistics: all zero, an empty map
  EXPECT_EQ(records[2].content, std::string(46, '\0'));
  EXPECT_EQ(records[3].opcode, 0x0E);  // Summary Offset of the Statistics group
  EXPECT_EQ(le(records[3].content, 0, 1), 0x0BU);
  EXPECT_EQ(le(records[3].content, 1, 8), records[2].offset);
  EXPECT_EQ(le(records[3].content, 9, 8), 9U + 46U);

  const Record& footer = records[4];
  ASSERT_EQ(footer.opcode, 0x02);
  ASSERT_EQ(footer.content.size(), 20U);
  EXPECT_EQ(le(footer.content, 0, 8), records[2].offset);  // summary_start
  EXPECT_EQ(le(footer.content, 8, 8), records[3].offset);  // summary_offset_start
  EXPECT_EQ(le(footer.content, 16, 4), crc_of(file, records[2].offset, footer.offset + 9 + 16));
}

TEST(McapWriter, ChunkHoldsSchemaChannelMessageAndIsIndexed) {
  const auto path = temp_file("one.mcap");
  {
    McapWriter writer(path);
    const auto schema = writer.add_schema("S", "jsonschema", std::string_view("{}"));
    EXPECT_EQ(schema, 1);
    const auto channel = writer.add_channel("/t", schema, "json", {{"k", "v"}});
    EXPECT_EQ(channel, 1);
    writer.write(channel, 7, 1000, 999, std::string_view("{\"a\":1}"));
    writer.close();
  }
  const std::string file = read_all(path);
  const auto records = records_of(file);
  // Header, Chunk, Message Index, Data End, Schema, Channel, Statistics, Chunk Index,
  // 4 Summary Offsets, Footer.
  ASSERT_EQ(records.size(), 13U);
  const Record& chunk = records[1];
  ASSERT_EQ(chunk.opcode, 0x06);
  EXPECT_EQ(le(chunk.content, 0, 8), 1000U);  // message_start_time
  EXPECT_EQ(le(chunk.content, 8, 8), 1000U);  // message_end_time
  const auto size = le(chunk.content, 16, 8);
  EXPECT_EQ(le(chunk.content, 28, 4), 0U);  // compression ""
  EXPECT_EQ(le(chunk.content, 32, 8), size);
  ASSERT_EQ(chunk.content.size(), 40U + size);
  const std::string inner = chunk.content.substr(40);
  EXPECT_EQ(le(chunk.content, 24, 4), crc_of(inner, 0, inner.size()));  // uncompressed_crc

  // Inside: Schema (id, name, encoding, data), Channel (id, schema, topic, encoding, metadata),
  // Message (channel, sequence, log time, publish time, data).
  const std::string schema = std::string("\x03\x1b\0\0\0\0\0\0\0\1\0", 11) +
                             std::string("\1\0\0\0S\x0a\0\0\0jsonschema\2\0\0\0{}", 25);
  const std::string channel = std::string("\x04\x20\0\0\0\0\0\0\0\1\0\1\0", 13) +
                              std::string("\2\0\0\0/t\4\0\0\0json\x0a\0\0\0\1\0\0\0k\1\0\0\0v", 28);
  const std::string message = std::string("\x05\x1d\0\0\0\0\0\0\0\1\0\7\0\0\0", 15) +
                              std::string("\xe8\3\0\0\0\0\0\0\xe7\3\0\0\0\0\0\0{\"a\":1}", 23);
  EXPECT_EQ(inner, schema + channel + message);
  // The chunk's records are the data section's copies; the summary holds the same bytes.
  EXPECT_EQ(records[4].opcode, 0x03);
  EXPECT_EQ(records[4].content, schema.substr(9));
  EXPECT_EQ(records[5].opcode, 0x04);
  EXPECT_EQ(records[5].content, channel.substr(9));

  const Record& index = records[2];  // Message Index: channel 1, one (log time, offset) pair
  ASSERT_EQ(index.opcode, 0x07);
  EXPECT_EQ(index.content, std::string("\1\0\x10\0\0\0\xe8\3\0\0\0\0\0\0", 14) +
                               std::string(1, static_cast<char>(schema.size() + channel.size())) +
                               std::string(7, '\0'));

  const Record& chunk_index = records[7];
  ASSERT_EQ(chunk_index.opcode, 0x08);
  EXPECT_EQ(le(chunk_index.content, 0, 8), 1000U);
  EXPECT_EQ(le(chunk_index.content, 8, 8), 1000U);
  EXPECT_EQ(le(chunk_index.content, 16, 8), chunk.offset);
  EXPECT_EQ(le(chunk_index.content, 24, 8), 9 + chunk.content.size());
  EXPECT_EQ(le(chunk_index.content, 32, 4), 10U);  // map: channel 1 -> its Message Index
  EXPECT_EQ(le(chunk_index.content, 36, 2), 1U);
  EXPECT_EQ(le(chunk_index.content, 38, 8), index.offset);
  EXPECT_EQ(le(chunk_index.content, 46, 8), 9 + index.content.size());
  EXPECT_EQ(le(chunk_index.content, 54, 4), 0U);  // compression ""
  EXPECT_EQ(le(chunk_index.content, 58, 8), size);
  EXPECT_EQ(le(chunk_index.content, 66, 8), size);

  const Record& statistics = records[6];
  ASSERT_EQ(statistics.opcode, 0x0B);
  EXPECT_EQ(le(statistics.content, 0, 8), 1U);   // messages
  EXPECT_EQ(le(statistics.content, 8, 2), 1U);   // schemas
  EXPECT_EQ(le(statistics.content, 10, 4), 1U);  // channels
  EXPECT_EQ(le(statistics.content, 22, 4), 1U);  // chunks
  EXPECT_EQ(le(statistics.content, 26, 8), 1000U);
  EXPECT_EQ(le(statistics.content, 34, 8), 1000U);
  EXPECT_EQ(statistics.content.substr(42), std::string("\x0a\0\0\0\1\0\1\0\0\0\0\0\0\0", 14));

  for (int group = 0; group < 4; ++group) {  // Schema, Channel, Statistics, Chunk Index groups
    const Record& offset = records[8 + group];
    ASSERT_EQ(offset.opcode, 0x0E);
    EXPECT_EQ(le(offset.content, 0, 1), records[4 + group].opcode);
    EXPECT_EQ(le(offset.content, 1, 8), records[4 + group].offset);
    EXPECT_EQ(le(offset.content, 9, 8), 9 + records[4 + group].content.size());
  }
  const Record& footer = records[12];
  EXPECT_EQ(le(footer.content, 0, 8), records[4].offset);
  EXPECT_EQ(le(footer.content, 8, 8), records[8].offset);
  EXPECT_EQ(le(footer.content, 16, 4), crc_of(file, records[4].offset, footer.offset + 9 + 16));
}

TEST(McapWriter, StartsANewChunkOnceTheThresholdIsReached) {
  const auto path = temp_file("chunks.mcap");
  McapWriter writer(path, 1000);
  const auto a = writer.add_channel("/a", 0, "json");
  const auto b = writer.add_channel("/b", 0, "json");
  const std::string payload(90, 'x');  // a Message record of 9 + 22 + 90 bytes
  for (int i = 0; i < 100; ++i) writer.write(i % 3 == 0 ? b : a, i, i, i, payload);
  writer.close();

  int chunks = 0, indexes = 0;
  for (const Record& r : records_of(read_all(path))) {
    if (r.opcode == 0x06) {
      ++chunks;
      EXPECT_LT(le(r.content, 16, 8), 1000U + 121U);  // never past the threshold by a message
    }
    if (r.opcode == 0x07) ++indexes;
  }
  // 8 messages in the first (after the two Channel records), 9 (1089 bytes) in each next, 2 left.
  EXPECT_EQ(chunks, 12);
  EXPECT_EQ(indexes, 2 * chunks);  // both channels in every chunk
}

TEST(McapWriter, DestructorClosesTheFile) {
  const auto path = temp_file("dropped.mcap");
  {
    McapWriter writer(path);
    writer.write(writer.add_channel("/a", 0, "json"), 0, 1, 1, std::string_view("{}"));
  }
  const std::string file = read_all(path);
  EXPECT_EQ(file.substr(file.size() - 8), kMagic);
  EXPECT_EQ(records_of(file).back().opcode, 0x02);
}

TEST(McapWriter, ErrorsNameTheFileAndTheCause) {
  const auto path = temp_file("no-such-dir") / "run.mcap";
  try {
    McapWriter writer(path);
    FAIL() << "created a file in a missing folder";
  } catch (const McapWriteError& e) {
    EXPECT_EQ(e.code().value(), ENOENT);
    EXPECT_NE(std::string(e.what()).find("create " + path.string()), std::string::npos) << e.what();
  }
}

// A full disk mid-recording: the write that failed ends the file, and close() (the destructor's
// too) adds nothing behind the torn record.
TEST(McapWriter, CloseAfterAFailedWriteWritesNothing) {
  const auto path = temp_file("full.mcap");
  std::signal(SIGXFSZ, SIG_IGN);  // past the limit, write() fails with EFBIG
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  rlimit small = saved;
  small.rlim_cur = 64 * 1024;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  {
    McapWriter writer(path);
    const std::uint16_t channel = writer.add_channel("/a", 0, "json");
    const std::string payload(16 * 1024, 'x');
    bool failed = false;
    for (std::uint32_t i = 0; i < 200 && !failed; ++i) {
      try {
        writer.write(channel, i, i, i, payload);
      } catch (const McapWriteError& e) {
        EXPECT_EQ(e.code().value(), EFBIG);
        failed = true;
      }
    }
    EXPECT_TRUE(failed) << "the chunks never reached the file size limit";
    const auto size = std::filesystem::file_size(path);
    EXPECT_NO_THROW(writer.close());
    EXPECT_EQ(std::filesystem::file_size(path), size);
  }
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &saved), 0);
  std::signal(SIGXFSZ, SIG_DFL);
}

TEST(McapWriter, RefusesUnknownIdsAndUseAfterClose) {
  McapWriter writer(temp_file("misuse.mcap"));
  EXPECT_THROW(writer.add_channel("/a", 1, "json"), std::invalid_argument);  // no schema 1
  EXPECT_THROW(writer.write(1, 0, 0, 0, std::string_view("{}")), std::invalid_argument);
  writer.close();
  writer.close();  // once only
  EXPECT_THROW(writer.add_channel("/a", 0, "json"), std::logic_error);
}

}  // namespace
