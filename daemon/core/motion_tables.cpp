#include "core/motion_tables.hpp"

#include <jointd/learned_state.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <utility>

namespace jointd::core {

namespace {

// [RT] Whether `blob` is a table of the learner whose own table `own` is (controller, joint,
// shape); else the reason in `err`. The cells' values were checked before the blob was posted.
bool same_learner(std::span<const std::byte> blob, std::span<const std::byte> own,
                  std::span<char> err) noexcept {
  learned::Header theirs;
  learned::Header ours;
  if (!learned::detail::read_header(blob, theirs, err)) return false;
  std::memcpy(&ours, own.data(), sizeof ours);
  if (theirs.kind != ours.kind) {
    return learned::detail::refuse(err, "table of controller '%.16s', expected '%.16s'",
                                   theirs.kind.data(), ours.kind.data());
  }
  if (theirs.joint != ours.joint) {
    return learned::detail::refuse(err, "table of joint '%.48s', expected '%.48s'",
                                   theirs.joint.data(), ours.joint.data());
  }
  if (!(theirs.shape == ours.shape) || theirs.cell_count != ours.cell_count ||
      blob.size() != own.size()) {
    return learned::detail::refuse(err, "a table of another shape (%zu bytes, expected %zu)",
                                   blob.size(), own.size());
  }
  return true;
}

}  // namespace

MotionTables::MotionTables(std::vector<std::vector<ControllerInstance*>> stages,
                           std::size_t motions)
    : learners_(stages.size()), motions_(motions) {
  for (std::size_t j = 0; j < stages.size(); ++j) {
    learners_[j].resize(stages[j].size());
    for (std::size_t s = 0; s < stages[j].size(); ++s) {
      if (stages[j][s]->learner() != nullptr) learners_[j][s].instance = stages[j][s];
    }
  }
}

void MotionTables::prepare() {
  for (auto& joint : learners_) {
    for (Learner& learner : joint) {
      if (learner.instance == nullptr) continue;
      const jointd_learner_ops& ops = *learner.instance->learner();
      learner.configured.resize(ops.state_size(learner.instance->handle()));
      if (ops.export_state(learner.instance->handle(), learner.configured.data(),
                           learner.configured.size()) != 0) {
        // A learner that cannot export keeps one table for every motion, as before.
        learner.configured.clear();
      }
      learner.tables.assign(motions_, learner.configured);
    }
  }
}

MotionTables::Learner* MotionTables::find(std::size_t joint, std::size_t stage,
                                          std::size_t motion) noexcept {
  return const_cast<Learner*>(std::as_const(*this).find(joint, stage, motion));
}

const MotionTables::Learner* MotionTables::find(std::size_t joint, std::size_t stage,
                                                std::size_t motion) const noexcept {
  if (joint >= learners_.size() || stage >= learners_[joint].size() || motion >= motions_) {
    return nullptr;
  }
  const Learner& learner = learners_[joint][stage];
  return learner.instance != nullptr ? &learner : nullptr;
}

void MotionTables::switch_motion(std::size_t from, std::size_t to) noexcept {
  if (from == to || from >= motions_ || to >= motions_) return;
  for (auto& joint : learners_) {
    for (Learner& learner : joint) {
      if (learner.instance == nullptr || learner.configured.empty()) continue;
      const jointd_learner_ops& ops = *learner.instance->learner();
      std::vector<std::byte>& left = learner.tables[from];
      const std::vector<std::byte>& entered = learner.tables[to];
      ops.export_state(learner.instance->handle(), left.data(), left.size());
      // The learner's own export (or a blob its import accepted before): it cannot refuse it.
      ops.import_state(learner.instance->handle(), entered.data(), entered.size(), nullptr, 0);
    }
  }
}

std::int32_t MotionTables::export_table(std::size_t joint, std::size_t stage, std::size_t motion,
                                        std::size_t current,
                                        std::span<std::byte> out) const noexcept {
  const Learner* learner = find(joint, stage, motion);
  if (learner == nullptr) return -1;
  if (motion == current) {
    return learner->instance->learner()->export_state(learner->instance->handle(), out.data(),
                                                      out.size());
  }
  const std::vector<std::byte>& table = learner->tables[motion];
  if (table.empty() || out.size() != table.size()) return -1;
  std::memcpy(out.data(), table.data(), table.size());
  return 0;
}

std::int32_t MotionTables::import_table(std::size_t joint, std::size_t stage, std::size_t motion,
                                        std::size_t current, std::span<const std::byte> blob,
                                        std::span<char> err) noexcept {
  Learner* learner = find(joint, stage, motion);
  if (learner == nullptr) {
    learned::detail::refuse(err, "no such learning stage or motion");
    return -1;
  }
  if (motion == current) {
    return learner->instance->learner()->import_state(learner->instance->handle(), blob.data(),
                                                      blob.size(), err.data(), err.size());
  }
  std::vector<std::byte>& table = learner->tables[motion];
  if (table.empty()) {
    learned::detail::refuse(err, "the controller could not export its table");
    return -1;
  }
  if (!same_learner(blob, table, err)) return -1;
  std::memcpy(table.data(), blob.data(), blob.size());
  return 0;
}

std::int32_t MotionTables::reset_table(std::size_t joint, std::size_t stage, std::size_t motion,
                                       std::size_t current) noexcept {
  Learner* learner = find(joint, stage, motion);
  if (learner == nullptr) return -1;
  if (motion == current) {
    learner->instance->learner()->reset(learner->instance->handle());
  } else {
    std::ranges::copy(learner->configured, learner->tables[motion].begin());
  }
  return 0;
}

std::size_t MotionTables::switch_bytes() const noexcept {
  std::size_t bytes = 0;
  for (const auto& joint : learners_) {
    for (const Learner& learner : joint) bytes += 2 * learner.configured.size();
  }
  return bytes;
}

}  // namespace jointd::core
