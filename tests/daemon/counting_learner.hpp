// A stand-in learning controller that counts the checkpoints and roll-backs it is asked for: the
// supervisor's and the balance guard's tests.
#pragma once

#include <jointd/controller_abi.h>

#include <cstddef>

namespace jointd::test {

struct CountingLearner {
  int checkpoints = 0;
  int rollbacks = 0;
};

const jointd_learner_ops kOps{
    [](const void*) -> std::size_t { return 0; },
    [](const void*, void*, std::size_t) { return 0; },
    [](void*, const void*, std::size_t, char*, std::size_t) { return 0; },
    [](void*) {},
    [](void* self) { ++static_cast<CountingLearner*>(self)->checkpoints; },
    [](void* self) { ++static_cast<CountingLearner*>(self)->rollbacks; },
    nullptr,
};

const jointd_controller_descriptor kDescriptor{
    JOINTD_CONTROLLER_ABI_VERSION,
    "counting",
    "test learner",
    JOINTD_RATE_TRAJECTORY,
    0,
    nullptr,
    [](const jointd_create_info*) -> void* { return new CountingLearner; },
    [](void* self) { delete static_cast<CountingLearner*>(self); },
    [](void*, const double*, char*, std::size_t) { return 0; },
    [](void*) {},
    [](void*) {},
    [](void*, const double*) {},
    [](void*, jointd_joint_signals*) {},
    &kOps};

}  // namespace jointd::test
