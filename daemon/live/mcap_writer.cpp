#include "live/mcap_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace jointd::live {
namespace {

constexpr std::array<std::byte, 8> kMagic = {std::byte{0x89}, std::byte{'M'}, std::byte{'C'},
                                             std::byte{'A'},  std::byte{'P'}, std::byte{0x30},
                                             std::byte{'\r'}, std::byte{'\n'}};

enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

constexpr std::array<std::uint32_t, 256> kCrcTable = [] {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int bit = 0; bit < 8; ++bit) c = (c & 1U) ? 0xEDB88320U ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}();

}  // namespace

std::uint32_t crc32(std::span<const std::byte> bytes, std::uint32_t crc) {
  crc = ~crc;
  for (std::byte b : bytes) {
    crc = kCrcTable[(crc ^ std::to_integer<std::uint32_t>(b)) & 0xFFU] ^ (crc >> 8);
  }
  return ~crc;
}

McapWriteError::McapWriteError(std::string_view operation, const std::filesystem::path& path,
                               int error)
    : std::system_error(error, std::generic_category(),
                        fmt::format("{} {}", operation, path.string())) {}

// Appends one record — opcode, uint64 content length, content — to `out`, little-endian as the
// spec says; the length is filled in when the record goes out of scope.
struct McapWriter::Record {
  Record(std::vector<std::byte>& out, std::uint8_t opcode) : out_(out), start_(out.size()) {
    u8(opcode);
    u64(0);
  }
  ~Record() {
    const std::uint64_t length = out_.size() - start_ - 9;
    for (int i = 0; i < 8; ++i) out_[start_ + 1 + i] = std::byte(length >> (8 * i));
  }
  Record(const Record&) = delete;
  Record& operator=(const Record&) = delete;

  void u8(std::uint8_t v) { out_.push_back(std::byte{v}); }
  void u16(std::uint16_t v) { little_endian(v, 2); }
  void u32(std::uint32_t v) { little_endian(v, 4); }
  void u64(std::uint64_t v) { little_endian(v, 8); }
  void bytes(std::span<const std::byte> b) { out_.insert(out_.end(), b.begin(), b.end()); }
  void string(std::string_view s) {
    u32(checked_u32(s.size()));
    bytes(std::as_bytes(std::span(s)));
  }
  // Maps and arrays: a uint32 byte length, then the entries `write_entries` appends.
  template <typename Entries>
  void prefixed(Entries write_entries) {
    const std::size_t at = out_.size();
    u32(0);
    write_entries();
    const std::uint32_t length = checked_u32(out_.size() - at - 4);
    for (int i = 0; i < 4; ++i) out_[at + i] = std::byte(length >> (8 * i));
  }

 private:
  void little_endian(std::uint64_t v, int width) {
    for (int i = 0; i < width; ++i) out_.push_back(std::byte(v >> (8 * i)));
  }
  static std::uint32_t checked_u32(std::size_t n) {
    if (n > std::numeric_limits<std::uint32_t>::max()) {
      throw std::length_error("an MCAP string, map or array is longer than 4 GiB");
    }
    return static_cast<std::uint32_t>(n);
  }

  std::vector<std::byte>& out_;
  std::size_t start_;
};

McapWriter::McapWriter(std::filesystem::path path, std::size_t chunk_size)
    : path_(std::move(path)), chunk_size_(chunk_size) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw McapWriteError("create", path_, errno);
  std::vector<std::byte> start(kMagic.begin(), kMagic.end());
  {
    Record header(start, kHeader);
    header.string("");  // profile: none of the well-known ones
    header.string("jointd");
  }
  write_out(start);
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (const std::exception&) {
    // A destructor cannot report; close() explicitly to see the error.
    if (fd_ >= 0) ::close(fd_);
  }
}

std::uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding,
                                     std::span<const std::byte> data) {
  if (schema_records_.size() >= std::numeric_limits<std::uint16_t>::max()) {
    throw std::length_error("an MCAP file holds at most 65535 schemas");
  }
  require_open();
  const auto id = static_cast<std::uint16_t>(schema_records_.size() + 1);
  std::vector<std::byte>& record_bytes = schema_records_.emplace_back();
  {
    Record schema(record_bytes, kSchema);
    schema.u16(id);
    schema.string(name);
    schema.string(encoding);
    schema.prefixed([&] { schema.bytes(data); });
  }
  // Also into the data section (the open chunk), ahead of every channel that refers to it.
  chunk_.records.insert(chunk_.records.end(), record_bytes.begin(), record_bytes.end());
  return id;
}

std::uint16_t McapWriter::add_channel(std::string_view topic, std::uint16_t schema_id,
                                      std::string_view message_encoding,
                                      const std::map<std::string, std::string>& metadata) {
  if (schema_id > schema_records_.size()) {
    throw std::invalid_argument(fmt::format("MCAP channel {}: no schema {}", topic, schema_id));
  }
  if (channel_records_.size() >= std::numeric_limits<std::uint16_t>::max()) {
    throw std::length_error("an MCAP file holds at most 65535 channels");
  }
  require_open();
  const auto id = static_cast<std::uint16_t>(channel_records_.size() + 1);
  std::vector<std::byte>& record_bytes = channel_records_.emplace_back();
  {
    Record channel(record_bytes, kChannel);
    channel.u16(id);
    channel.u16(schema_id);
    channel.string(topic);
    channel.string(message_encoding);
    channel.prefixed([&] {
      for (const auto& [key, value] : metadata) {
        channel.string(key);
        channel.string(value);
      }
    });
  }
  channel_message_counts_.push_back(0);
  chunk_.records.insert(chunk_.records.end(), record_bytes.begin(), record_bytes.end());
  return id;
}

void McapWriter::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                       std::uint64_t publish_time_ns, std::span<const std::byte> payload) {
  require_open();
  if (channel_id == 0 || channel_id > channel_records_.size()) {
    throw std::invalid_argument(fmt::format("MCAP message on unknown channel {}", channel_id));
  }
  chunk_.index[channel_id].emplace_back(log_time_ns, chunk_.records.size());
  {
    Record message(chunk_.records, kMessage);
    message.u16(channel_id);
    message.u32(sequence);
    message.u64(log_time_ns);
    message.u64(publish_time_ns);
    message.bytes(payload);
  }
  const auto widen = [](std::uint64_t& start, std::uint64_t& end, bool first, std::uint64_t t) {
    start = first ? t : std::min(start, t);
    end = first ? t : std::max(end, t);
  };
  widen(chunk_.start_time, chunk_.end_time, !chunk_.has_messages, log_time_ns);
  widen(start_time_, end_time_, message_count_ == 0, log_time_ns);
  chunk_.has_messages = true;
  ++message_count_;
  ++channel_message_counts_[channel_id - 1];
  if (chunk_.records.size() >= chunk_size_) flush_chunk();
}

void McapWriter::require_open() const {
  if (fd_ < 0) throw std::logic_error(fmt::format("{}: written to after close()", path_.string()));
}

void McapWriter::write_out(std::span<const std::byte> bytes) {
  data_crc_ = crc32(bytes, data_crc_);
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      // The file ends here: a close() after this (the destructor's too) must not append a Data
      // End and a summary behind a torn record.
      const int error = errno;
      ::close(fd_);
      fd_ = -1;
      throw McapWriteError("write", path_, error);
    }
    bytes = bytes.subspan(static_cast<std::size_t>(n));
    file_offset_ += static_cast<std::uint64_t>(n);
  }
}

void McapWriter::flush_chunk() {
  if (chunk_.records.empty()) return;
  ChunkIndex entry;
  entry.start_time = chunk_.start_time;
  entry.end_time = chunk_.end_time;
  entry.offset = file_offset_;
  entry.records_size = chunk_.records.size();
  std::vector<std::byte> out;
  out.reserve(chunk_.records.size() + 64);
  {
    Record chunk(out, kChunk);
    chunk.u64(chunk_.start_time);
    chunk.u64(chunk_.end_time);
    chunk.u64(chunk_.records.size());  // uncompressed_size
    chunk.u32(crc32(chunk_.records));
    chunk.string("");  // compression: none
    chunk.u64(chunk_.records.size());
    chunk.bytes(chunk_.records);
  }
  entry.length = out.size();
  for (const auto& [channel_id, channel_entries] : chunk_.index) {
    entry.message_index_offsets[channel_id] = entry.offset + out.size();
    Record index(out, kMessageIndex);
    index.u16(channel_id);
    const auto& entries = channel_entries;  // clang 14 captures no structured binding
    index.prefixed([&] {
      for (const auto& [log_time, offset] : entries) {
        index.u64(log_time);
        index.u64(offset);
      }
    });
  }
  entry.message_index_length = out.size() - entry.length;
  write_out(out);
  chunk_indexes_.push_back(std::move(entry));
  chunk_ = OpenChunk{};
}

// The statistics record: the counts of everything, and of each channel's messages.
void McapWriter::append_statistics(std::vector<std::byte>& out) const {
  Record statistics(out, kStatistics);
  statistics.u64(message_count_);
  statistics.u16(static_cast<std::uint16_t>(schema_records_.size()));
  statistics.u32(static_cast<std::uint32_t>(channel_records_.size()));
  statistics.u32(0);  // attachments
  statistics.u32(0);  // metadata
  statistics.u32(static_cast<std::uint32_t>(chunk_indexes_.size()));
  statistics.u64(start_time_);
  statistics.u64(end_time_);
  statistics.prefixed([&] {
    for (std::size_t i = 0; i < channel_message_counts_.size(); ++i) {
      statistics.u16(static_cast<std::uint16_t>(i + 1));
      statistics.u64(channel_message_counts_[i]);
    }
  });
}

// One chunk index record per chunk written, with its message indexes' offsets.
void McapWriter::append_chunk_indexes(std::vector<std::byte>& out) const {
  for (const ChunkIndex& c : chunk_indexes_) {
    Record index(out, kChunkIndex);
    index.u64(c.start_time);
    index.u64(c.end_time);
    index.u64(c.offset);
    index.u64(c.length);
    index.prefixed([&] {
      for (const auto& [channel_id, offset] : c.message_index_offsets) {
        index.u16(channel_id);
        index.u64(offset);
      }
    });
    index.u64(c.message_index_length);
    index.string("");
    index.u64(c.records_size);  // compressed_size
    index.u64(c.records_size);  // uncompressed_size
  }
}

void McapWriter::close() {
  if (fd_ < 0) return;
  flush_chunk();
  std::vector<std::byte> out;
  {
    Record data_end(out, kDataEnd);
    data_end.u32(data_crc_);
  }
  write_out(out);

  // The summary, grouped by opcode; channels before the statistics that count their messages.
  const std::uint64_t summary_start = file_offset_;
  out.clear();
  struct Group {
    std::uint8_t opcode;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  const auto group = [&](std::uint8_t opcode, auto write_records) {
    const std::size_t at = out.size();
    write_records();
    if (out.size() > at) groups.push_back({opcode, summary_start + at, out.size() - at});
  };
  const auto copy_all = [&](const std::vector<std::vector<std::byte>>& records) {
    for (const auto& r : records) out.insert(out.end(), r.begin(), r.end());
  };
  group(kSchema, [&] { copy_all(schema_records_); });
  group(kChannel, [&] { copy_all(channel_records_); });
  group(kStatistics, [&] { append_statistics(out); });
  group(kChunkIndex, [&] { append_chunk_indexes(out); });
  const std::uint64_t summary_offset_start = summary_start + out.size();
  for (const Group& g : groups) {
    Record offset(out, kSummaryOffset);
    offset.u8(g.opcode);
    offset.u64(g.start);
    offset.u64(g.length);
  }
  {
    Record footer(out, kFooter);
    footer.u64(summary_start);
    footer.u64(summary_offset_start);
    footer.u32(0);  // summary_crc, below
  }
  // The summary CRC covers the summary up to and including summary_offset_start.
  const std::uint32_t summary_crc = crc32(std::span(out).first(out.size() - 4));
  for (int i = 0; i < 4; ++i) out[out.size() - 4 + i] = std::byte(summary_crc >> (8 * i));
  out.insert(out.end(), kMagic.begin(), kMagic.end());
  write_out(out);

  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw McapWriteError("close", path_, errno);
}

}  // namespace jointd::live
