// Built as if against a future controller_abi.h.
#include "minimal_controller.hpp"

namespace {
jointd_controller_descriptor make_descriptor() {
  jointd_controller_descriptor d = jointd::test::minimal_descriptor("wrong_abi", nullptr, 0);
  d.abi_version = JOINTD_CONTROLLER_ABI_VERSION + 1;
  return d;
}
const jointd_controller_descriptor kDescriptor = make_descriptor();
}  // namespace

JOINTD_TEST_EXPORT_DESCRIPTOR(kDescriptor)
