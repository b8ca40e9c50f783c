// A recording of the live view's channels as an MCAP file (https://mcap.dev/spec), the format
// Foxglove opens for recorded runs. Debian packages no MCAP writer, so this is the project's own,
// checked against the format authors' reader (@mcap/core, tests/live/mcap-reader).
//
// The file is indexed and uncompressed: Schema, Channel and Message records go into Chunks
// (compression "", with their CRC32), each chunk followed by one Message Index per channel in it;
// close() ends the data section (Data End with the data section's CRC) and writes the summary —
// Schemas, Channels, Statistics, Chunk Indexes, then a Summary Offset per group — and the Footer.
// A file cut short by a crash has no summary; its chunks before the cut are still whole.
//
// Not for the RT thread: it allocates, writes files and throws. Errors throw McapWriteError,
// whose what() names the operation, the file and strerror, e.g. "write run.mcap: No space left
// on device".
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace jointd::live {

class McapWriteError : public std::system_error {
 public:
  McapWriteError(std::string_view operation, const std::filesystem::path& path, int error);
};

// CRC-32 (ISO-HDLC, the zlib one) that MCAP uses; `crc` carries a running value across calls.
std::uint32_t crc32(std::span<const std::byte> bytes, std::uint32_t crc = 0);

class McapWriter {
 public:
  static constexpr std::size_t kDefaultChunkSize = 1024 * 1024;

  // Creates (or truncates) `path` and writes the magic and the Header (profile "", library
  // "jointd"). A chunk is written out once its records reach `chunk_size` bytes.
  explicit McapWriter(std::filesystem::path path, std::size_t chunk_size = kDefaultChunkSize);
  // Closes the file if close() was not called; errors then are lost, so call close().
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // A schema, e.g. ("jointd.JointState", "jsonschema", <the JSON schema>). Ids start at 1.
  std::uint16_t add_schema(std::string_view name, std::string_view encoding,
                           std::span<const std::byte> data);
  std::uint16_t add_schema(std::string_view name, std::string_view encoding,
                           std::string_view data) {
    return add_schema(name, encoding, std::as_bytes(std::span(data)));
  }
  // A topic whose messages follow `schema_id` (0: none), e.g. ("/joints/l_knee_pitch", id,
  // "json", {}). Ids start at 1.
  std::uint16_t add_channel(std::string_view topic, std::uint16_t schema_id,
                            std::string_view message_encoding,
                            const std::map<std::string, std::string>& metadata = {});

  // One message on a channel from add_channel(); times in nanoseconds of the recording's epoch.
  void write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
             std::uint64_t publish_time_ns, std::span<const std::byte> payload);
  void write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
             std::uint64_t publish_time_ns, std::string_view payload) {
    write(channel_id, sequence, log_time_ns, publish_time_ns, std::as_bytes(std::span(payload)));
  }

  // Writes the last chunk, the summary and the footer, and closes the file. Once only; later
  // calls do nothing, as do calls after a failed write (which closed the file where it failed).
  void close();

  const std::filesystem::path& path() const noexcept { return path_; }

 private:
  struct Record;  // one record being serialised (mcap_writer.cpp)
  struct ChunkIndex {
    std::uint64_t start_time = 0, end_time = 0, offset = 0, length = 0;
    std::map<std::uint16_t, std::uint64_t> message_index_offsets;
    std::uint64_t message_index_length = 0, records_size = 0;
  };
  struct OpenChunk {
    std::vector<std::byte> records;
    std::uint64_t start_time = 0, end_time = 0;
    bool has_messages = false;
    // Per channel, (log time, offset of the Message record in `records`).
    std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> index;
  };

  void require_open() const;
  void write_out(std::span<const std::byte> bytes);
  void flush_chunk();
  void append_statistics(std::vector<std::byte>& out) const;
  void append_chunk_indexes(std::vector<std::byte>& out) const;

  std::filesystem::path path_;
  std::size_t chunk_size_;
  int fd_ = -1;
  std::uint64_t file_offset_ = 0;
  std::uint32_t data_crc_ = 0;  // of every byte written so far, for Data End

  std::vector<std::vector<std::byte>> schema_records_;   // summary copies, id = index + 1
  std::vector<std::vector<std::byte>> channel_records_;  // summary copies, id = index + 1
  std::vector<std::uint64_t> channel_message_counts_;
  OpenChunk chunk_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::uint64_t message_count_ = 0, start_time_ = 0, end_time_ = 0;
};

}  // namespace jointd::live
