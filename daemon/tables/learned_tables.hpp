// Learned tables (FAM, ILC: any controller with jointd_learner_ops) from the non-RT side: export,
// import and reset of one learning stage, and their files in the state directory.
//
// While the RT thread runs, a learner operation is carried out by it, at the start of a tick,
// through the control loop's mailbox (one request at a time; a caller finding it busy retries).
// Before the RT thread starts and after the loop has finished nobody else touches the learners,
// so the operation runs directly on the calling thread. Callers never block the RT thread: they
// poll (the control socket's server) or sleep between polls (the main loop's periodic save).
//
// Files: <state_dir>/<motion>/<joint>.<controller>.table, one table per motion of the library
// (the learners keep one per motion: core/motion_tables.hpp), the learner's self-describing blob
// (plugins/abi/include/jointd/learned_state.hpp), replaced atomically (daemon/persist), so a
// kill -9 during a save leaves the previous table. Beside them <state_dir>/<motion>/motion.hash,
// the hash of the motion file the tables were learned on: a motion changed on disk (another
// hash) starts its tables afresh, each old one kept as <table>.motion-changed.<n>. At start each
// table found is imported if it matches (controller, joint, shape, checksum); one that does not is
// renamed <table>.rejected.<n> (every generation kept) and the learner starts empty. A table that
// is there but cannot be read (permissions, I/O error) stops the start (TableFileError): the first
// save would overwrite it. A reset first keeps the table it replaces as <table>.before-reset.<n>.
// Tables from before tables per motion (<state_dir>/<joint>.<controller>.table) are moved to the
// default motion's folder at start.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/control_loop.hpp"

namespace jointd::tables {

// A learning stage: the joint and the index in its trajectory stages.
struct LearnerRef {
  std::size_t joint = 0;
  std::size_t stage = 0;
};

class LearnerGateway;

// A table file jointd must not overwrite and cannot use: the start is refused with this reason.
class TableFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One learner operation in flight. poll() until it returns true, then read the outcome.
class LearnerCall {
 public:
  enum class Kind { kExport, kImport, kReset };

  ~LearnerCall();
  LearnerCall(const LearnerCall&) = delete;
  LearnerCall& operator=(const LearnerCall&) = delete;

  // Posts, collects or runs the operation; true once it has finished.
  bool poll();
  bool ok() const noexcept { return ok_; }
  const std::string& error() const noexcept { return error_; }  // why it failed
  std::span<const std::byte> state() const;                     // the export's blob, sealed
  std::uint64_t tick() const noexcept { return tick_; }         // the loop tick it ran at
  LearnerRef learner() const noexcept { return learner_; }
  std::size_t motion() const noexcept { return motion_; }
  Kind kind() const noexcept { return kind_; }

 private:
  friend class LearnerGateway;
  LearnerCall(LearnerGateway& gateway, Kind kind, LearnerRef learner, std::size_t motion,
              std::shared_ptr<std::vector<std::byte>> payload);
  rt::Request request() const;
  void finish(std::int32_t status, std::uint64_t tick);
  void refuse(std::string_view reason);  // done, refused before it reached the learner

  LearnerGateway& gateway_;
  Kind kind_;
  LearnerRef learner_;
  std::size_t motion_;  // whose table: an index of the loop's motion library
  std::shared_ptr<std::vector<std::byte>> payload_;  // the RT thread may write it until collected
  std::optional<rt::Mailbox::Ticket> ticket_;
  bool done_ = false;
  bool ok_ = false;
  std::string error_;
  std::uint64_t tick_ = 0;
};

class LearnerGateway {
 public:
  explicit LearnerGateway(core::ControlLoop& loop);

  // The RT thread is about to run: from now until the loop finishes, use the mailbox.
  void mark_running() noexcept { running_.store(true, std::memory_order_release); }

  const std::vector<LearnerRef>& learners() const noexcept { return learners_; }
  const core::ControlLoop& loop() const noexcept { return loop_; }
  const core::ControllerInstance& instance(LearnerRef learner) const;
  const std::string& joint_name(LearnerRef learner) const;
  const std::string& motion_name(std::size_t motion) const;

  // An operation on the table `learner` keeps for `motion` (an index of the loop's library): the
  // learner's own while that motion runs, its stored one otherwise (core/motion_tables.hpp).
  std::unique_ptr<LearnerCall> start(LearnerCall::Kind kind, LearnerRef learner, std::size_t motion,
                                     std::span<const std::byte> blob = {});
  // For threads that may wait: polls `call`, sleeping in between, until it finished (true) or
  // `timeout` passed (false; the call is then abandoned safely when destroyed).
  static bool wait(LearnerCall& call, std::chrono::milliseconds timeout);

 private:
  friend class LearnerCall;
  bool via_mailbox() const noexcept;
  void run_directly(LearnerCall& call);
  void abandon(rt::Mailbox::Ticket ticket, std::shared_ptr<std::vector<std::byte>> payload);
  void collect_abandoned();

  core::ControlLoop& loop_;
  std::vector<LearnerRef> learners_;
  std::atomic<bool> running_{false};
  std::mutex mutex_;  // non-RT threads only: direct calls and the abandoned tickets
  std::vector<std::pair<rt::Mailbox::Ticket, std::shared_ptr<std::vector<std::byte>>>> abandoned_;
};

class LearnedTables {
 public:
  // An empty `state_dir` keeps no tables: saving and loading are refused with the reason.
  // `motion_hashes` has one entry per motion of the loop's library (config/motion_file.hpp).
  LearnedTables(LearnerGateway& gateway, std::filesystem::path state_dir,
                std::vector<std::uint64_t> motion_hashes);

  bool kept() const noexcept { return !state_dir_.empty(); }
  const std::filesystem::path& state_dir() const noexcept { return state_dir_; }
  std::size_t motion_count() const noexcept { return motion_hashes_.size(); }
  // The learner's table file for `motion`; empty when the joint's or the motion's name cannot be
  // a file name.
  std::filesystem::path file_of(LearnerRef learner, std::size_t motion) const;

  // Start-up, before the RT thread: moves tables from before tables per motion into the default
  // motion's folder, sets aside the tables of a motion whose hash changed, clears temporary files
  // of crashed saves, imports every table that matches, sets aside those that do not. Logs each
  // outcome; throws TableFileError for a file that is there but cannot be read or set aside.
  void warm_start();
  // Saves every learner's table of every motion, waiting for each export (the main thread:
  // periodically and at the stop). Logs failures; returns how many were saved.
  std::size_t save_all(std::chrono::milliseconds timeout_per_table);

  // Writes an exported blob as the learner's table of `motion`; throws persist::FileError or
  // std::runtime_error (no state directory, unusable joint or motion name).
  void write(LearnerRef learner, std::size_t motion, std::span<const std::byte> blob) const;
  std::vector<std::byte> read(LearnerRef learner, std::size_t motion) const;
  // Keeps the exported table a reset is about to replace as the next <table>.before-reset.<n>;
  // returns its path. Throws as write().
  std::filesystem::path keep_before_reset(LearnerRef learner, std::size_t motion,
                                          std::span<const std::byte> blob) const;

  LearnerGateway& gateway() noexcept { return gateway_; }

 private:
  std::filesystem::path folder_of(std::size_t motion) const;  // empty: not kept
  std::filesystem::path checked_file_of(LearnerRef learner, std::size_t motion) const;
  void migrate_single_motion_tables();
  void check_motion_hash(std::size_t motion);
  void warm_start(LearnerRef learner, std::size_t motion, const std::filesystem::path& file);

  LearnerGateway& gateway_;
  std::filesystem::path state_dir_;
  std::vector<std::uint64_t> motion_hashes_;
};

}  // namespace jointd::tables
