// Parameter declarations a plugin author got wrong must not build (jointd/param_decls.hpp). ctest
// only compiles this file (tests/loader/CMakeLists.txt): as it is it must compile, and with each
// PLANT_* macro it must fail with the problem named. The clean compile proves the failures come
// from the planted mistakes, not from the command line.
#include <jointd/param_decls.hpp>

#include <cstddef>

namespace {

constexpr const char* kModes[] = {"slow", "fast", nullptr};
enum class Mode { kSlow, kFast };

#ifdef PLANT_DEFAULT_OUTSIDE_RANGE
constexpr double kGainDefault = 1.5;
#else
constexpr double kGainDefault = 0.5;
#endif
#ifdef PLANT_ENUM_RANGE
constexpr double kLastMode = 2;  // three modes where two are declared
#else
constexpr double kLastMode = jointd::plugin::last_choice(kModes);
#endif

constexpr auto kParams = jointd::plugin::declare_params({
    {"gain", JOINTD_PARAM_DOUBLE, "", 0, 1, kGainDefault, "a gain", nullptr, 0},
    {"mode", JOINTD_PARAM_ENUM, "", 0, kLastMode, 0, "a mode", kModes, 0},
#ifdef PLANT_DUPLICATE_NAME
    {"gain", JOINTD_PARAM_DOUBLE, "", 0, 1, 0.5, "the same name again", nullptr, 0},
#endif
});

#ifdef PLANT_MISSPELT_NAME
constexpr std::size_t kGain = jointd::plugin::param_index(kParams, "gian");
#else
constexpr std::size_t kGain = jointd::plugin::param_index(kParams, "gain");
#endif
constexpr std::size_t kMode = jointd::plugin::param_index(kParams, "mode");
static_assert(kParams.size() == 2 && kGain == 0 && kMode == 1);

#ifdef PLANT_CHOICE_ORDER
static_assert(jointd::plugin::choice_is(kModes, "slow", Mode::kFast));
#elif defined(PLANT_MISSPELT_CHOICE)
static_assert(jointd::plugin::choice_is(kModes, "sloow", Mode::kSlow));
#else
static_assert(jointd::plugin::choice_is(kModes, "slow", Mode::kSlow));
static_assert(jointd::plugin::choice_is(kModes, "fast", Mode::kFast));
#endif

}  // namespace
