#include "tables/learned_tables.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <jointd/learned_state.hpp>
#include <jointd/persist/atomic_file.hpp>

#include <algorithm>
#include <array>
#include <cstring>
#include <stdexcept>
#include <system_error>
#include <thread>

namespace jointd::tables {

namespace {

constexpr std::size_t kErrorTextSize = core::ControlLoop::kErrorTextSize;

core::ControlLoop::RequestKind request_kind(LearnerCall::Kind kind) {
  switch (kind) {
    case LearnerCall::Kind::kExport:
      return core::ControlLoop::kExportState;
    case LearnerCall::Kind::kImport:
      return core::ControlLoop::kImportState;
    case LearnerCall::Kind::kReset:
      break;
  }
  return core::ControlLoop::kResetState;
}

// Joint names come from the HAL config; only plain ones become file names.
bool usable_as_file_name(const std::string& name) {
  return !name.empty() && name.front() != '.' && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == '.';
  });
}

std::string table_file_name(const std::string& joint, const char* controller) {
  return fmt::format("{}.{}.table", joint, controller);
}

}  // namespace

LearnerCall::LearnerCall(LearnerGateway& gateway, Kind kind, LearnerRef learner, std::size_t motion,
                         std::shared_ptr<std::vector<std::byte>> payload)
    : gateway_(gateway),
      kind_(kind),
      learner_(learner),
      motion_(motion),
      payload_(std::move(payload)) {}

LearnerCall::~LearnerCall() {
  if (ticket_ && !done_) gateway_.abandon(*ticket_, std::move(payload_));
}

std::span<const std::byte> LearnerCall::state() const {
  if (kind_ != Kind::kExport || !ok_) return {};
  return *payload_;
}

void LearnerCall::refuse(std::string_view reason) {
  done_ = true;
  ok_ = false;
  error_ = fmt::format("{} {} ({}): table refused: {}", gateway_.joint_name(learner_),
                       gateway_.instance(learner_).descriptor().name, gateway_.motion_name(motion_),
                       reason);
}

void LearnerCall::finish(std::int32_t status, std::uint64_t tick) {
  done_ = true;
  tick_ = tick;
  // The RT thread only copied the table; its checksum is computed here, off the RT thread.
  const bool unsealable = status == 0 && kind_ == Kind::kExport && !learned::seal(*payload_);
  ok_ = status == 0 && !unsealable;
  if (ok_) return;
  const std::string& joint = gateway_.joint_name(learner_);
  const char* controller = gateway_.instance(learner_).descriptor().name;
  switch (kind_) {
    case Kind::kImport: {
      const char* reason =
          reinterpret_cast<const char*>(payload_->data() + payload_->size() - kErrorTextSize);
      refuse(std::string_view(reason, strnlen(reason, kErrorTextSize)));
      break;
    }
    case Kind::kExport:
      error_ = unsealable ? fmt::format(
                                "{} {}: the exported table is not a jointd learned-state "
                                "blob (learned_state.hpp)",
                                joint, controller)
                          : fmt::format("{} {}: the controller could not export its table", joint,
                                        controller);
      break;
    case Kind::kReset:
      error_ = fmt::format("{} {}: not a learning stage", joint, controller);
      break;
  }
}

bool LearnerCall::poll() {
  if (done_) return true;
  rt::Mailbox& mailbox = gateway_.loop_.mailbox();
  if (ticket_) {
    if (const auto completion = mailbox.try_collect(*ticket_)) {
      finish(completion->status, completion->tick);
      return true;
    }
    // The loop's last tick has served the mailbox for the last time: nothing will complete the
    // request now, and nothing else touches the learners, so do it here.
    if (!gateway_.loop_.finished()) return false;
    if (const auto completion = mailbox.try_collect(*ticket_)) {
      finish(completion->status, completion->tick);
      return true;
    }
    ticket_.reset();
    gateway_.run_directly(*this);
    return true;
  }
  if (!gateway_.via_mailbox()) {
    gateway_.run_directly(*this);
    return true;
  }
  gateway_.collect_abandoned();
  ticket_ = mailbox.try_post(request());
  return false;
}

LearnerGateway::LearnerGateway(core::ControlLoop& loop) : loop_(loop) {
  const auto& joints = loop_.joints();
  for (std::size_t j = 0; j < joints.size(); ++j) {
    for (std::size_t s = 0; s < joints[j].trajectory_stages.size(); ++s) {
      if (joints[j].trajectory_stages[s]->learner() != nullptr) learners_.push_back({j, s});
    }
  }
}

rt::Request LearnerCall::request() const {
  return rt::Request{static_cast<std::uint32_t>(request_kind(kind_)),
                     core::ControlLoop::table_target(learner_.joint, learner_.stage, motion_),
                     std::span(payload_->data(), payload_->size())};
}

const std::string& LearnerGateway::motion_name(std::size_t motion) const {
  return loop_.trajectory().names().at(motion);
}

const core::ControllerInstance& LearnerGateway::instance(LearnerRef learner) const {
  return *loop_.joints().at(learner.joint).trajectory_stages.at(learner.stage);
}

const std::string& LearnerGateway::joint_name(LearnerRef learner) const {
  return loop_.joints().at(learner.joint).info.name;
}

bool LearnerGateway::via_mailbox() const noexcept {
  return running_.load(std::memory_order_acquire) && !loop_.finished();
}

std::unique_ptr<LearnerCall> LearnerGateway::start(LearnerCall::Kind kind, LearnerRef learner,
                                                   std::size_t motion,
                                                   std::span<const std::byte> blob) {
  const core::ControllerInstance& stage = instance(learner);
  if (stage.learner() == nullptr) {
    throw std::invalid_argument(joint_name(learner) + " " + stage.descriptor().name +
                                " does not learn");
  }
  if (motion >= loop_.trajectory().motion_count()) {
    throw std::invalid_argument(fmt::format("motion {} is not one of the library", motion));
  }
  auto payload = std::make_shared<std::vector<std::byte>>();
  switch (kind) {
    case LearnerCall::Kind::kExport:
      payload->resize(stage.learner()->state_size(stage.handle()));
      break;
    case LearnerCall::Kind::kImport:
      payload->assign(blob.begin(), blob.end());
      payload->resize(blob.size() + kErrorTextSize);
      break;
    case LearnerCall::Kind::kReset:
      break;
  }
  auto call = std::unique_ptr<LearnerCall>(
      new LearnerCall(*this, kind, learner, motion, std::move(payload)));
  // The checksum and the cells are verified here, so the RT thread's import is a bounded copy;
  // a blob that fails never reaches it.
  std::array<char, kErrorTextSize> why{};
  if (kind == LearnerCall::Kind::kImport && !learned::check_sealed(blob, why)) {
    call->refuse(why.data());
  }
  return call;
}

bool LearnerGateway::wait(LearnerCall& call, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!call.poll()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(250));
  }
  return true;
}

void LearnerGateway::run_directly(LearnerCall& call) {
  const std::lock_guard lock(mutex_);
  call.finish(loop_.carry_out(call.request()), loop_.counters().ticks);
}

void LearnerGateway::abandon(rt::Mailbox::Ticket ticket,
                             std::shared_ptr<std::vector<std::byte>> payload) {
  const std::lock_guard lock(mutex_);
  abandoned_.emplace_back(ticket, std::move(payload));
}

void LearnerGateway::collect_abandoned() {
  const std::lock_guard lock(mutex_);
  std::erase_if(abandoned_, [this](const auto& entry) {
    return loop_.mailbox().try_collect(entry.first).has_value() || loop_.finished();
  });
}

LearnedTables::LearnedTables(LearnerGateway& gateway, std::filesystem::path state_dir,
                             std::vector<std::uint64_t> motion_hashes)
    : gateway_(gateway),
      state_dir_(std::move(state_dir)),
      motion_hashes_(std::move(motion_hashes)) {}

std::filesystem::path LearnedTables::folder_of(std::size_t motion) const {
  const std::string& name = gateway_.motion_name(motion);
  if (!kept() || !usable_as_file_name(name)) return {};
  return state_dir_ / name;
}

std::filesystem::path LearnedTables::file_of(LearnerRef learner, std::size_t motion) const {
  const std::filesystem::path folder = folder_of(motion);
  const std::string& joint = gateway_.joint_name(learner);
  if (folder.empty() || !usable_as_file_name(joint)) return {};
  return folder / table_file_name(joint, gateway_.instance(learner).descriptor().name);
}

std::filesystem::path LearnedTables::checked_file_of(LearnerRef learner, std::size_t motion) const {
  if (!kept()) {
    throw std::runtime_error("no state directory: set daemon.state_dir to keep learned tables");
  }
  if (folder_of(motion).empty()) {
    throw std::runtime_error("motion name '" + gateway_.motion_name(motion) +
                             "' cannot name a folder (letters, digits, '_', '-', '.')");
  }
  std::filesystem::path file = file_of(learner, motion);
  if (file.empty()) {
    throw std::runtime_error("joint name '" + gateway_.joint_name(learner) +
                             "' cannot name a table file (letters, digits, '_', '-', '.')");
  }
  return file;
}

void LearnedTables::write(LearnerRef learner, std::size_t motion,
                          std::span<const std::byte> blob) const {
  const std::filesystem::path file = checked_file_of(learner, motion);
  std::filesystem::create_directories(file.parent_path());
  persist::write_file_atomically(file, blob, 0640);
}

std::vector<std::byte> LearnedTables::read(LearnerRef learner, std::size_t motion) const {
  return persist::read_file(checked_file_of(learner, motion));
}

std::filesystem::path LearnedTables::keep_before_reset(LearnerRef learner, std::size_t motion,
                                                       std::span<const std::byte> blob) const {
  return persist::write_new_generation(checked_file_of(learner, motion), "before-reset", blob,
                                       0640);
}

namespace {

// A file that is there but cannot be read, or a refused table that cannot be set aside, would be
// overwritten by the first save: the start is refused instead, the file left as it is.
[[noreturn]] void refuse_start(const std::filesystem::path& file, const std::system_error& e) {
  throw TableFileError(fmt::format(
      "{}: {} (errno {}); the learned table is left untouched and jointd does not start, so "
      "that no save can overwrite it: make it readable, or move it away to start afresh",
      file.string(), e.what(), e.code().value()));
}

std::string hash_text(std::uint64_t hash) {
  return fmt::format("{:016x}\n", hash);
}

}  // namespace

void LearnedTables::warm_start() {
  if (!kept()) return;
  std::error_code error;
  std::filesystem::create_directories(state_dir_, error);
  if (error) {
    spdlog::warn("state directory {}: {}; learned tables will not be kept", state_dir_.string(),
                 error.message());
    return;
  }
  migrate_single_motion_tables();
  for (std::size_t motion = 0; motion < motion_count(); ++motion) {
    if (folder_of(motion).empty()) {
      spdlog::warn("motion '{}': its name cannot name a folder; its tables are not kept",
                   gateway_.motion_name(motion));
      continue;
    }
    check_motion_hash(motion);
    for (const LearnerRef learner : gateway_.learners()) {
      const std::filesystem::path file = file_of(learner, motion);
      if (file.empty()) {
        if (motion == 0) {
          spdlog::warn("joint '{}': its name cannot name a table file; its table is not kept",
                       gateway_.joint_name(learner));
        }
        continue;
      }
      warm_start(learner, motion, file);
    }
  }
}

// Tables from before tables per motion were the one motion's a run had: the default motion's.
void LearnedTables::migrate_single_motion_tables() {
  const std::size_t motion = gateway_.loop().trajectory().default_motion();
  for (const LearnerRef learner : gateway_.learners()) {
    const std::filesystem::path target = file_of(learner, motion);
    if (target.empty()) continue;
    const std::filesystem::path old = state_dir_ / target.filename();
    try {
      persist::remove_stale_temp_files(old);
      if (!persist::present(old)) continue;
      if (persist::present(target)) {
        spdlog::warn(
            "{}: a table from before tables per motion, left as it is: motion '{}' has "
            "its own ({})",
            old.string(), gateway_.motion_name(motion), target.string());
        continue;
      }
      std::filesystem::create_directories(target.parent_path());
      std::filesystem::rename(old, target);
      spdlog::info("{}: a table from before tables per motion, now the default motion '{}''s: {}",
                   old.string(), gateway_.motion_name(motion), target.string());
    } catch (const std::system_error& e) {  // persist::FileError, filesystem_error
      refuse_start(old, e);
    }
  }
}

// The tables of a motion whose file changed (another hash) are another motion's: set aside.
void LearnedTables::check_motion_hash(std::size_t motion) {
  const std::filesystem::path folder = folder_of(motion);
  const std::filesystem::path hash_file = folder / "motion.hash";
  const std::string expected = hash_text(motion_hashes_.at(motion));
  try {
    std::filesystem::create_directories(folder);
    if (persist::present(hash_file)) {
      const std::vector<std::byte> bytes = persist::read_file(hash_file);
      const std::string recorded(reinterpret_cast<const char*>(bytes.data()), bytes.size());
      if (recorded == expected) return;
      std::size_t kept = 0;
      for (const LearnerRef learner : gateway_.learners()) {
        const std::filesystem::path file = file_of(learner, motion);
        if (file.empty() || !persist::present(file)) continue;
        persist::move_aside(file, "motion-changed");
        ++kept;
      }
      spdlog::warn(
          "motion '{}' changed on disk (hash {}, its tables were learned on {}): its "
          "tables start afresh; {} old table(s) kept as <table>.motion-changed.<n> in {}",
          gateway_.motion_name(motion), expected.substr(0, 16),
          recorded.substr(0, recorded.find('\n')), kept, folder.string());
    }
    persist::write_file_atomically(hash_file, std::as_bytes(std::span(expected)), 0640);
  } catch (const std::system_error& e) {  // persist::FileError, filesystem_error
    refuse_start(hash_file, e);
  }
}

void LearnedTables::warm_start(LearnerRef learner, std::size_t motion,
                               const std::filesystem::path& file) {
  std::vector<std::byte> blob;
  try {
    if (const std::size_t stale = persist::remove_stale_temp_files(file); stale > 0) {
      spdlog::info("{}: removed {} temporary file(s) of an interrupted save", file.string(), stale);
    }
    if (!persist::present(file)) return;  // no table yet: the learner starts empty
    blob = persist::read_file(file);
  } catch (const persist::FileError& e) {
    refuse_start(file, e);
  }
  const auto call = gateway_.start(LearnerCall::Kind::kImport, learner, motion, blob);
  call->poll();  // before the RT thread: runs at once
  if (call->ok()) {
    spdlog::info("{}: learned table loaded (warm start)", file.string());
    return;
  }
  try {
    const std::filesystem::path rejected = persist::move_aside(file, "rejected");
    spdlog::warn("{}: {}; kept as {}, the learner starts empty", file.string(), call->error(),
                 rejected.filename().string());
  } catch (const persist::FileError& e) {
    refuse_start(file, e);
  }
}

std::size_t LearnedTables::save_all(std::chrono::milliseconds timeout_per_table) {
  if (!kept()) return 0;
  std::size_t saved = 0;
  for (std::size_t motion = 0; motion < motion_count(); ++motion) {
    for (const LearnerRef learner : gateway_.learners()) {
      if (file_of(learner, motion).empty()) continue;
      const auto call = gateway_.start(LearnerCall::Kind::kExport, learner, motion);
      if (!LearnerGateway::wait(*call, timeout_per_table)) {
        spdlog::warn("{} ({}): table export not served within {} ms; not saved",
                     gateway_.joint_name(learner), gateway_.motion_name(motion),
                     timeout_per_table.count());
        continue;
      }
      try {
        if (!call->ok()) throw std::runtime_error(call->error());
        write(learner, motion, call->state());
        ++saved;
      } catch (const std::exception& e) {
        spdlog::error("saving the learned table of {} ({}): {}", gateway_.joint_name(learner),
                      gateway_.motion_name(motion), e.what());
      }
    }
  }
  return saved;
}

}  // namespace jointd::tables
