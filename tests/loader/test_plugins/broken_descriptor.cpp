// The right ABI version, but a parameter whose default lies outside its own range.
#include "minimal_controller.hpp"

namespace {
const jointd_param_decl kParams[] = {
    {"gain", JOINTD_PARAM_DOUBLE, "", 0.0, 1.0, 5.0, "a gain", nullptr, 0},
};
const jointd_controller_descriptor kDescriptor =
    jointd::test::minimal_descriptor("broken_descriptor", kParams, 1);
}  // namespace

JOINTD_TEST_EXPORT_DESCRIPTOR(kDescriptor)
