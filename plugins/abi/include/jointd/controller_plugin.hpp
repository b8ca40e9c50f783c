// C++ side of the controller ABI for plugin authors: write a class, export it with
// JOINTD_EXPORT_CONTROLLER(Class), and this adapter builds the C descriptor. It turns exceptions
// from the non-RT calls into error messages, so none crosses the C boundary.
//
// The class provides: static kName, kSummary, kRate, params() (span of jointd_param_decl, best
// declared with param_decls.hpp, which also names their positions at compile time);
// a constructor from jointd_create_info; std::string configure(std::span<const double>) returning
// "" or a reason; activate(); deactivate(); set_params(span) noexcept; update(signals&) noexcept.
// A learning controller adds state_size(), export_state(), import_state(), reset(), checkpoint()
// and rollback(), detected at compile time, and one that measures a delay itself
// delay_estimate(jointd_delay_estimate&) noexcept -> bool.
#pragma once

#include <jointd/controller_abi.h>

#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <span>
#include <string>

namespace jointd::plugin {

inline void write_error(char* err, std::size_t err_len, const char* text) noexcept {
  if (err != nullptr && err_len > 0) std::snprintf(err, err_len, "%s", text);
}

// True, with the reason in err, when a value breaks its declaration: not finite, outside
// [min, max], or not whole for an int, bool or enum. The adapter checks this before every
// configure, so no controller repeats the declared ranges in code.
inline bool declared_param_problem(const char* controller, std::span<const jointd_param_decl> decls,
                                   const double* values, char* err, std::size_t err_len) noexcept {
  for (std::size_t i = 0; i < decls.size(); ++i) {
    const jointd_param_decl& d = decls[i];
    const double v = values[i];
    if ((d.flags & JOINTD_PARAM_AUTO) != 0u && v == JOINTD_PARAM_AUTO_VALUE) continue;
    const char* format = nullptr;
    if (!std::isfinite(v)) {
      format = "%s.%s: %g is not a finite number";
    } else if (v < d.min_value || v > d.max_value) {
      format = "%s.%s: %g is outside [%g, %g] %s";
    } else if (d.type != JOINTD_PARAM_DOUBLE && v != std::trunc(v)) {
      format = "%s.%s: %g is not a whole number";
    }
    if (format == nullptr) continue;
    if (err != nullptr && err_len > 0) {
      std::snprintf(err, err_len, format, controller, d.name, v, d.min_value, d.max_value, d.unit);
    }
    return true;
  }
  return false;
}

// The fraction of its own learning rate a learner uses this tick: 2^-n for the supervisor's
// slow-down n in the signals' flags (JOINTD_SIGNAL_SLOWDOWN_MASK), 1 when it has none.
inline double learning_rate_scale(std::uint32_t flags) noexcept {
  return std::ldexp(1.0, -static_cast<int>((flags & JOINTD_SIGNAL_SLOWDOWN_MASK) >>
                                           JOINTD_SIGNAL_SLOWDOWN_SHIFT));
}

template <class C>
concept Learner = requires(C& c, const C& cc, std::span<std::byte> out,
                           std::span<const std::byte> in, std::span<char> err) {
  { cc.state_size() } -> std::same_as<std::size_t>;
  { cc.export_state(out) } -> std::same_as<bool>;
  { c.import_state(in, err) } -> std::same_as<bool>;
  c.reset();
  c.checkpoint();
  c.rollback();
};

template <class C>
concept DelayMeasuring = requires(const C& cc, jointd_delay_estimate& out) {
  { cc.delay_estimate(out) } -> std::same_as<bool>;
};

// Whether a declared parameter's value is its `auto` (JOINTD_PARAM_AUTO).
inline bool is_auto(const jointd_param_decl& decl, double value) noexcept {
  return (decl.flags & JOINTD_PARAM_AUTO) != 0u && value == JOINTD_PARAM_AUTO_VALUE;
}

template <class C>
struct Adapter {
  static C& self(void* p) noexcept { return *static_cast<C*>(p); }
  static const C& self(const void* p) noexcept { return *static_cast<const C*>(p); }

  static void* create(const jointd_create_info* info) noexcept {
    try {
      return new C(*info);
    } catch (...) {
      return nullptr;
    }
  }
  static void destroy(void* p) noexcept { delete static_cast<C*>(p); }
  static int configure(void* p, const double* values, char* err, std::size_t err_len) noexcept {
    if (declared_param_problem(C::kName, C::params(), values, err, err_len)) return -1;
    try {
      const std::string problem = self(p).configure(std::span(values, C::params().size()));
      if (problem.empty()) return 0;
      write_error(err, err_len, problem.c_str());
    } catch (const std::exception& e) {
      write_error(err, err_len, e.what());
    } catch (...) {
      write_error(err, err_len, "unknown exception in configure");
    }
    return -1;
  }
  static void activate(void* p) noexcept { self(p).activate(); }
  static void deactivate(void* p) noexcept { self(p).deactivate(); }
  static void set_params(void* p, const double* values) noexcept {
    self(p).set_params(std::span(values, C::params().size()));
  }
  static void update(void* p, jointd_joint_signals* io) noexcept { self(p).update(*io); }

  static std::size_t state_size(const void* p) noexcept { return self(p).state_size(); }
  static int export_state(const void* p, void* buf, std::size_t len) noexcept {
    return self(p).export_state(std::span(static_cast<std::byte*>(buf), len)) ? 0 : -1;
  }
  static int import_state(void* p, const void* buf, std::size_t len, char* err,
                          std::size_t err_len) noexcept {
    const bool ok = self(p).import_state(std::span(static_cast<const std::byte*>(buf), len),
                                         std::span(err, err == nullptr ? 0 : err_len));
    return ok ? 0 : -1;
  }
  static void reset(void* p) noexcept { self(p).reset(); }
  static void checkpoint(void* p) noexcept { self(p).checkpoint(); }
  static void rollback(void* p) noexcept { self(p).rollback(); }
  static int delay_estimate(const void* p, jointd_delay_estimate* out) noexcept {
    return self(p).delay_estimate(*out) ? 0 : -1;
  }
  static constexpr auto delay_estimate_op() noexcept {
    if constexpr (DelayMeasuring<C>) {
      return &delay_estimate;
    } else {
      return static_cast<int (*)(const void*, jointd_delay_estimate*)>(nullptr);
    }
  }

  static inline const jointd_learner_ops learner_ops{
      &state_size, &export_state, &import_state,      &reset,
      &checkpoint, &rollback,     delay_estimate_op()};

  static constexpr const jointd_learner_ops* learner() noexcept {
    if constexpr (Learner<C>) {
      return &learner_ops;
    } else {
      return nullptr;
    }
  }

  static inline const jointd_controller_descriptor descriptor{JOINTD_CONTROLLER_ABI_VERSION,
                                                              C::kName,
                                                              C::kSummary,
                                                              C::kRate,
                                                              C::params().size(),
                                                              C::params().data(),
                                                              &create,
                                                              &destroy,
                                                              &configure,
                                                              &activate,
                                                              &deactivate,
                                                              &set_params,
                                                              &update,
                                                              learner()};
};

}  // namespace jointd::plugin

#define JOINTD_EXPORT_CONTROLLER(Class)                                                 \
  extern "C" __attribute__((visibility("default"))) const jointd_controller_descriptor* \
  jointd_controller_entry(void) {                                                       \
    return &::jointd::plugin::Adapter<Class>::descriptor;                               \
  }
