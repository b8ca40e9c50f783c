// A do-nothing controller for the loader's refusal tests: each test plugin exports a descriptor
// built from it with one field spoiled.
#pragma once

#include <jointd/controller_abi.h>

namespace jointd::test {

inline void* minimal_create(const jointd_create_info*) {
  static int instance;
  return &instance;
}
inline void minimal_destroy(void*) {}
inline int minimal_configure(void*, const double*, char*, size_t) {
  return 0;
}
inline void minimal_lifecycle(void*) {}
inline void minimal_set_params(void*, const double*) {}
inline void minimal_update(void*, jointd_joint_signals*) {}

constexpr jointd_controller_descriptor minimal_descriptor(const char* name,
                                                          const jointd_param_decl* params,
                                                          size_t param_count) {
  return {JOINTD_CONTROLLER_ABI_VERSION,
          name,
          "test controller",
          JOINTD_RATE_JOINT,
          param_count,
          params,
          &minimal_create,
          &minimal_destroy,
          &minimal_configure,
          &minimal_lifecycle,
          &minimal_lifecycle,
          &minimal_set_params,
          &minimal_update,
          nullptr};
}

}  // namespace jointd::test

#define JOINTD_TEST_EXPORT_DESCRIPTOR(descriptor)                                       \
  extern "C" __attribute__((visibility("default"))) const jointd_controller_descriptor* \
  jointd_controller_entry(void) {                                                       \
    return &(descriptor);                                                               \
  }
