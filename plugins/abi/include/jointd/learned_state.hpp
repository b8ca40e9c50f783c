// The self-describing blob a learning controller exports through jointd_learner_ops and the daemon
// stores as a table file: a fixed header (magic, format version, controller kind, joint, table
// shape and input ranges, CRC-32 of the payload) followed by the cells as doubles. Import checks
// every field, so a table of another joint, shape or range, a truncated or corrupted file is
// refused with a reason instead of being silently misread. Header-only; no allocation.
//
// The work is split by thread. On the RT thread (the learner ops) a blob is only a bounded copy:
// write_blob fills the header's O(1) fields and memcpys the cells, leaving the checksum 0
// ("unsealed"); read_blob checks the header against the table and memcpys the cells back. The
// O(table) checks run on the daemon's side, off the RT thread: seal() computes the CRC-32 of an
// exported blob before it leaves the process, check_sealed() verifies the checksum, the size and
// that every cell is finite before a blob is handed to an import.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace jointd::learned {

inline constexpr std::array<char, 8> kMagic{'J', 'O', 'I', 'N', 'T', 'D', 'L', 'S'};
inline constexpr std::uint32_t kFormatVersion = 1;

// Shape and ranges of a table: up to four axes, unused ones zero.
struct Shape {
  std::array<std::uint32_t, 4> sizes{};
  std::array<double, 4> ranges{};

  std::size_t cell_count() const noexcept {
    std::size_t count = 1;
    for (std::uint32_t s : sizes) count *= s == 0 ? 1 : s;
    return count;
  }
  bool operator==(const Shape&) const = default;
};

struct Header {
  std::array<char, 8> magic = kMagic;
  std::uint32_t format_version = kFormatVersion;
  std::uint32_t payload_crc32 = 0;
  std::array<char, 16> kind{};   // controller name, NUL-padded
  std::array<char, 48> joint{};  // joint name, NUL-padded
  Shape shape;
  std::uint64_t cell_count = 0;
  std::uint64_t updates = 0;  // learning updates applied so far (informational)
};
static_assert(sizeof(Header) == 144, "the table file header is part of the on-disk format");

// The largest table a learner may declare: its export, import, checkpoint and roll-back copy it on
// the RT thread, and the budget for one such copy is 100 us of the 4 ms period. 512 KiB copies in
// 100 us at 5 GB/s, a slow embedded PC's memory bus (bench/daemon/table_bench,
// docs/performance.md).
inline constexpr std::size_t kMaxRtTableBytes = 512 * 1024;

// Bitwise CRC-32 (IEEE 802.3). Off the RT thread only: about 10 ns a byte.
inline std::uint32_t crc32(std::span<const std::byte> data) noexcept {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::byte b : data) {
    crc ^= static_cast<std::uint32_t>(b);
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

inline std::size_t blob_size(const Shape& shape) noexcept {
  return sizeof(Header) + shape.cell_count() * sizeof(double);
}

template <std::size_t N>
void copy_name(std::array<char, N>& out, std::string_view name) noexcept {
  out.fill('\0');
  std::memcpy(out.data(), name.data(), name.size() < N - 1 ? name.size() : N - 1);
}

// [RT] Writes the header and the cells into `out` (blob_size(shape) bytes), unsealed: a bounded
// copy. False if `out` is too small.
inline bool write_blob(std::span<std::byte> out, std::string_view kind, std::string_view joint,
                       const Shape& shape, std::span<const double> cells,
                       std::uint64_t updates) noexcept {
  if (cells.size() != shape.cell_count() || out.size() < blob_size(shape)) return false;
  Header header;
  copy_name(header.kind, kind);
  copy_name(header.joint, joint);
  header.shape = shape;
  header.cell_count = cells.size();
  header.updates = updates;
  const auto payload = std::as_bytes(cells);
  std::memcpy(out.data(), &header, sizeof header);
  std::memcpy(out.data() + sizeof header, payload.data(), payload.size());
  return true;
}

namespace detail {
// Writes the reason into `err` and returns false; `fmt` is always one of this file's literals.
template <class... Args>
bool refuse(std::span<char> err, const char* fmt, Args... args) noexcept {
  if (!err.empty()) std::snprintf(err.data(), err.size(), fmt, args...);  // NOLINT
  return false;
}

// A header of this format, whatever its controller, joint and shape.
inline bool read_header(std::span<const std::byte> blob, Header& header,
                        std::span<char> err) noexcept {
  if (blob.size() < sizeof(Header)) {
    return refuse(err, "truncated: %zu bytes, a header alone is %zu", blob.size(), sizeof(Header));
  }
  std::memcpy(&header, blob.data(), sizeof header);
  if (header.magic != kMagic) return refuse(err, "not a jointd learned-state file (bad magic)");
  if (header.format_version != kFormatVersion) {
    return refuse(err, "format version %u, expected %u", header.format_version, kFormatVersion);
  }
  return true;
}
}  // namespace detail

// [RT] Checks `blob`'s header against what this controller expects and copies the cells into
// `cells_out`: a bounded copy. The checksum and the cells' values are check_sealed()'s, done
// before the blob reaches the RT thread. On refusal writes the reason into `err` and leaves
// `cells_out` untouched.
inline bool read_blob(std::span<const std::byte> blob, std::string_view kind,
                      std::string_view joint, const Shape& expected, std::span<double> cells_out,
                      std::uint64_t& updates_out, std::span<char> err) noexcept {
  auto fail = [&](const char* fmt, auto... args) { return detail::refuse(err, fmt, args...); };
  Header header;
  if (!detail::read_header(blob, header, err)) return false;
  Header wanted;
  copy_name(wanted.kind, kind);
  copy_name(wanted.joint, joint);
  if (header.kind != wanted.kind) {
    return fail("table of controller '%.16s', expected '%.*s'", header.kind.data(),
                static_cast<int>(kind.size()), kind.data());
  }
  if (header.joint != wanted.joint) {
    return fail("table of joint '%.48s', expected '%.*s'", header.joint.data(),
                static_cast<int>(joint.size()), joint.data());
  }
  for (std::size_t axis = 0; axis < expected.sizes.size(); ++axis) {
    if (header.shape.sizes[axis] != expected.sizes[axis]) {
      return fail("axis %zu has %u sets, expected %u", axis, header.shape.sizes[axis],
                  expected.sizes[axis]);
    }
    if (header.shape.ranges[axis] != expected.ranges[axis]) {
      return fail("axis %zu range %g, expected %g", axis, header.shape.ranges[axis],
                  expected.ranges[axis]);
    }
  }
  const std::size_t cells = expected.cell_count();
  if (header.cell_count != cells || cells_out.size() != cells) {
    return fail("%llu cells, expected %zu", static_cast<unsigned long long>(header.cell_count),
                cells);
  }
  if (blob.size() != blob_size(expected)) {
    return fail("size %zu bytes, expected %zu (truncated or padded)", blob.size(),
                blob_size(expected));
  }
  const auto payload = blob.subspan(sizeof(Header));
  std::memcpy(cells_out.data(), payload.data(), payload.size());
  updates_out = header.updates;
  return true;
}

// Off the RT thread: the size the header of `blob` announces, or 0 if it has no header.
inline std::size_t announced_size(std::span<const std::byte> blob) noexcept {
  if (blob.size() < sizeof(Header)) return 0;
  Header header;
  std::memcpy(&header, blob.data(), sizeof header);
  if (header.cell_count > (SIZE_MAX - sizeof(Header)) / sizeof(double)) return 0;
  return sizeof(Header) + header.cell_count * sizeof(double);
}

// Off the RT thread: stores the CRC-32 of the payload of an exported blob in its header. False if
// `blob` is not a whole blob.
inline bool seal(std::span<std::byte> blob) noexcept {
  if (blob.size() < sizeof(Header) || announced_size(blob) != blob.size()) return false;
  const std::uint32_t crc = crc32(blob.subspan(sizeof(Header)));
  std::memcpy(blob.data() + offsetof(Header, payload_crc32), &crc, sizeof crc);
  return true;
}

// Off the RT thread: true if `blob` is whole (its size is what its header announces), its
// checksum matches and every cell is finite; else the reason in `err`. What read_blob leaves out.
inline bool check_sealed(std::span<const std::byte> blob, std::span<char> err) noexcept {
  auto fail = [&](const char* fmt, auto... args) { return detail::refuse(err, fmt, args...); };
  Header header;
  if (!detail::read_header(blob, header, err)) return false;
  if (announced_size(blob) != blob.size()) {
    return fail("size %zu bytes, its header announces %llu cells (truncated or padded)",
                blob.size(), static_cast<unsigned long long>(header.cell_count));
  }
  const auto payload = blob.subspan(sizeof(Header));
  if (crc32(payload) != header.payload_crc32) return fail("payload checksum mismatch (corrupt)");
  double cell = 0;
  for (std::size_t i = 0; i < header.cell_count; ++i) {
    std::memcpy(&cell, payload.data() + i * sizeof(double), sizeof(double));
    if (!std::isfinite(cell)) return fail("cell %zu is not finite", i);
  }
  return true;
}

// The learner ops (controller_plugin.hpp's Learner concept) of a controller whose learned state is
// one table of doubles. Derived provides: kName; joint_name(); shape(); cells() (mutable and
// const); update_count() and set_update_count(); state_replaced(), told after an import, a reset
// or a roll-back replaced the table (e.g. to forget a half-accumulated cycle). Call
// size_checkpoint() at configure, once the table exists.
template <class Derived>
class TableLearner {
 public:
  std::size_t state_size() const { return blob_size(self().shape()); }
  bool export_state(std::span<std::byte> out) const noexcept {
    return write_blob(out, Derived::kName, self().joint_name(), self().shape(), self().cells(),
                      self().update_count());
  }
  bool import_state(std::span<const std::byte> blob, std::span<char> err) noexcept {
    std::uint64_t updates = 0;
    if (!read_blob(blob, Derived::kName, self().joint_name(), self().shape(), self().cells(),
                   updates, err)) {
      return false;
    }
    self().set_update_count(updates);
    self().state_replaced();
    return true;
  }
  void reset() noexcept {
    std::ranges::fill(self().cells(), 0.0);
    self().state_replaced();
  }
  void checkpoint() noexcept { std::ranges::copy(self().cells(), checkpoint_.begin()); }
  void rollback() noexcept {
    std::ranges::copy(checkpoint_, self().cells().begin());
    self().state_replaced();
  }

 protected:
  void size_checkpoint() {
    const auto cells = self().cells();
    checkpoint_.assign(cells.begin(), cells.end());
  }

 private:
  Derived& self() noexcept { return static_cast<Derived&>(*this); }
  const Derived& self() const noexcept { return static_cast<const Derived&>(*this); }
  std::vector<double> checkpoint_;
};

}  // namespace jointd::learned
