// Every learner's table per motion of the library (docs/motions.md, "Learned tables per motion"):
// the current motion's is in the learner itself, every other motion's in a buffer of the learner's
// exported size, allocated once at prepare(). A switch of motion is two bounded copies per
// learner through its ABI (jointd_learner_ops): export into the motion left, import from the
// motion entered — no allocation, no checksum (the buffers are the learner's own exports, or
// blobs verified off the RT thread before they were stored). Table requests of the mailbox name
// their motion and act on the learner or on the buffer, whichever holds that motion's table at
// the tick they are served, so a save or load never races a switch. Everything after prepare()
// is [RT].
#pragma once

#include <jointd/controller_abi.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/controller_instance.hpp"

namespace jointd::core {

class MotionTables {
 public:
  // `stages[j]` are joint j's trajectory-rate stages; those with learner ops get tables.
  MotionTables(std::vector<std::vector<ControllerInstance*>> stages, std::size_t motions);

  // Off-RT, before any table is imported: every motion's buffer holds the learner's table as
  // configured (empty), also kept as the table a reset returns to.
  void prepare();

  // [RT] Each learner leaves motion `from` for `to`.
  void switch_motion(std::size_t from, std::size_t to) noexcept;

  // [RT] The table of motion `motion` of (joint, stage), while `current` is in the learners:
  // 0 done, -1 refused (no such learner or motion, a payload of the wrong size; an import's
  // reason in `err`).
  std::int32_t export_table(std::size_t joint, std::size_t stage, std::size_t motion,
                            std::size_t current, std::span<std::byte> out) const noexcept;
  std::int32_t import_table(std::size_t joint, std::size_t stage, std::size_t motion,
                            std::size_t current, std::span<const std::byte> blob,
                            std::span<char> err) noexcept;
  std::int32_t reset_table(std::size_t joint, std::size_t stage, std::size_t motion,
                           std::size_t current) noexcept;

  std::size_t motions() const noexcept { return motions_; }
  // Bytes a switch copies: twice every learner's table (docs/performance.md).
  std::size_t switch_bytes() const noexcept;

 private:
  struct Learner {
    ControllerInstance* instance = nullptr;      // none: not a learning stage
    std::vector<std::vector<std::byte>> tables;  // one per motion; the current one's is stale
    std::vector<std::byte> configured;           // the table as configured
  };
  Learner* find(std::size_t joint, std::size_t stage, std::size_t motion) noexcept;
  const Learner* find(std::size_t joint, std::size_t stage, std::size_t motion) const noexcept;

  std::vector<std::vector<Learner>> learners_;  // [joint][stage]
  std::size_t motions_;
};

}  // namespace jointd::core
