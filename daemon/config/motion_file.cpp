#include "config/motion_file.hpp"

#include <jointd/settings/document.hpp>
#include <jointd/settings/read_fields.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "config/daemon_config.hpp"
#include "config/gait_file.hpp"

namespace jointd::config {

namespace {

constexpr double kDegreesPerRadian = 1.0 / settings::kRadiansPerDegree;
// Samples of each keyframe interval at which the interpolated path is checked.
constexpr std::size_t kChecksPerInterval = 32;
// Samples of a shape's cycle at which its path is checked.
constexpr std::size_t kShapeChecks = 512;
// How near a keyframe's `phase` must be to its place on the grid k / N, in cycles: an exporter's
// six digits (0.083333 for 1/12) are on it.
constexpr double kPhaseTolerance = 1e-6;

// FNV-1a, 64 bits: a fingerprint of the motion, not a security measure.
class Fingerprint {
 public:
  void add(const void* bytes, std::size_t size) {
    for (std::size_t i = 0; i < size; ++i) {
      hash_ ^= static_cast<const unsigned char*>(bytes)[i];
      hash_ *= 0x100000001b3ULL;
    }
  }
  void add(double value) { add(&value, sizeof value); }
  void add(const std::string& text) { add(text.data(), text.size() + 1); }
  std::uint64_t value() const noexcept { return hash_; }

 private:
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
};

std::string degrees(double radians) {
  std::ostringstream out;
  out.precision(4);
  out << radians * kDegreesPerRadian;
  return out.str();
}

void check_in_range(const settings::ConfigReader& at, const hal::JointInfo& joint, double position,
                    const std::string& what) {
  if (position >= joint.position_min && position <= joint.position_max) return;
  at.fail(joint.name + ": " + what + degrees(position) + " deg, outside its range [" +
          degrees(joint.position_min) + ", " + degrees(joint.position_max) +
          "] deg (hal.joints[].range)");
}

// The keyframed joints, each a HAL joint, none twice.
std::vector<std::size_t> keyframed_joints(const settings::ConfigReader& list,
                                          std::span<const hal::JointInfo> joints) {
  std::vector<std::size_t> indices;
  for (std::size_t i = 0; i < list.text_list().size(); ++i) {
    const std::size_t index = joint_index(joints, list[i], list[i].text());
    if (std::find(indices.begin(), indices.end(), index) != indices.end()) {
      list[i].fail("joint '" + joints[index].name + "' is listed twice");
    }
    indices.push_back(index);
  }
  return indices;
}

// Where a path goes furthest beyond what its joint allows, of one kind (range, velocity,
// acceleration): the excess over the limit and the sample it is at.
struct Worst {
  double excess = 0;
  double value = 0;
  std::size_t sample = 0;
  std::size_t joint = 0;
  void observe(double over, double at_value, std::size_t at_sample, std::size_t at_joint) {
    if (over <= excess) return;
    *this = Worst{over, at_value, at_sample, at_joint};
  }
};

// Where a check of the sampled paths points to: the file's entry that a sample of a joint is
// blamed on.
using EntryOf = std::function<settings::ConfigReader(std::size_t sample, std::size_t joint)>;

// `count` phases spread evenly over the cycle.
std::vector<double> even_samples(std::size_t count) {
  std::vector<double> phases(count);
  for (std::size_t i = 0; i < count; ++i) {
    phases[i] = static_cast<double>(i) / static_cast<double>(count);
  }
  return phases;
}

// Samples each moving joint's path at `samples` (phases): its position within range, its
// velocity and acceleration within the joint's limits. The worst excess is reported at the
// entry `entry_of` names, with `hint` at the end.
void check_paths(const motion::CyclicMotion& motion, std::span<const double> samples,
                 std::span<const std::size_t> moving, std::span<const hal::JointInfo> joints,
                 std::span<const MotionLimits> limits, const EntryOf& entry_of,
                 const std::string& hint) {
  const std::size_t n = joints.size();
  std::vector<double> position(n), velocity(n), acceleration(n);
  Worst range, fast, sharp;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const double phase = samples[i];
    motion.sample(phase, position, velocity);
    motion.sample_acceleration(phase, acceleration);
    for (const std::size_t j : moving) {
      range.observe(
          std::max(joints[j].position_min - position[j], position[j] - joints[j].position_max),
          position[j], i, j);
      fast.observe(std::abs(velocity[j]) - limits[j].velocity, velocity[j], i, j);
      sharp.observe(std::abs(acceleration[j]) - limits[j].acceleration, acceleration[j], i, j);
    }
  }
  const auto at = [&](const Worst& worst) { return entry_of(worst.sample, worst.joint); };
  const auto near = [&](const Worst& worst) {
    std::ostringstream where;
    where << " near phase " << samples[worst.sample];
    return where.str();
  };
  if (range.excess > 0) {
    check_in_range(at(range), joints[range.joint], range.value,
                   "the path reaches" + near(range) + " ");
  }
  const auto refuse = [&](const Worst& worst, double limit, const char* unit, const char* what) {
    at(worst).fail(joints[worst.joint].name + ": the path's " + what + " reaches " +
                   degrees(worst.value) + " " + unit + near(worst) +
                   ", beyond the joint's limit of " + degrees(limit) + " " + unit +
                   " (motion.limits): " + hint);
  };
  if (fast.excess > 0) refuse(fast, limits[fast.joint].velocity, "deg/s", "velocity");
  if (sharp.excess > 0) {
    refuse(sharp, limits[sharp.joint].acceleration, "deg/s²", "acceleration");
  }
}

// Where each keyframe is in the cycle: on the grid k / N (its `phase`, within kPhaseTolerance, or
// none), or, in a file whose keyframes have `time_s`, at time_s / period_s, anywhere.
struct KeyframePhases {
  bool stamped = false;
  std::vector<double> phases;  // stamped: each keyframe's
};

KeyframePhases keyframe_phases(const settings::ConfigReader& root,
                               const settings::ConfigReader& keyframes) {
  KeyframePhases at;
  at.stamped = keyframes[0]["time_s"].defined();
  // The file's own period: the one its time stamps were taken in (a config's override scales
  // the motion, as it does a keyframed one).
  const double period = at.stamped ? root["period_s"].number(0.1, 600) : 0;
  const std::size_t count = keyframes.size();
  double previous = -1;
  for (std::size_t k = 0; k < count; ++k) {
    const settings::ConfigReader frame = keyframes[k];
    settings::allow_only(frame, kKeyframeKeys);
    const settings::ConfigReader phase_at = frame["phase"];
    const settings::ConfigReader time_at = frame["time_s"];
    if (at.stamped != time_at.defined() || (at.stamped && phase_at.defined())) {
      (time_at.defined() ? time_at : frame)
          .fail(
              "every keyframe of a file is at a `time_s` (free spacing) or none is (the grid "
              "k / N, its `phase` optional): keyframes[0] " +
              std::string(at.stamped ? "has" : "has no") + " `time_s`");
    }
    if (at.stamped) {
      const double time = time_at.number(0, 600);
      if (time >= period) {
        std::ostringstream why;
        why << "a time is in [0, period_s = " << period << "): the cycle's end is time 0 again";
        time_at.fail(why.str());
      }
      if (time <= previous) time_at.fail("keyframes must be in order of increasing time");
      previous = time;
      at.phases.push_back(time / period);
      continue;
    }
    const double grid = static_cast<double>(k) / static_cast<double>(count);
    if (!phase_at.defined()) {
      previous = grid;
      continue;
    }
    const double phase = phase_at.number(0, 1);
    if (phase >= 1) phase_at.fail("a phase is in [0, 1): the cycle's end is phase 0 again");
    if (phase <= previous) phase_at.fail("keyframes must be in order of increasing phase");
    previous = phase;
    if (std::abs(phase - grid) > kPhaseTolerance) {
      std::ostringstream why;
      why << "keyframe " << k << " of " << count << " must be at phase " << grid << " (within "
          << kPhaseTolerance
          << " of a cycle): the periodic interpolant takes keyframes at equispaced phases k / N; "
             "keyframes at other times take `time_s` instead of `phase`";
      phase_at.fail(why.str());
    }
  }
  if (at.stamped && count < 2) keyframes.fail("expected two keyframes or more at `time_s`");
  return at;
}

// How far keyframe k of a track is off the line through its two neighbours (rad), at the
// keyframes' `phases`, around the wrap.
double off_neighbours(const std::vector<double>& track, const std::vector<double>& phases,
                      std::size_t k) {
  const std::size_t n = track.size();
  if (n < 3) return 0;
  const std::size_t before = (k + n - 1) % n;
  const std::size_t after = (k + 1) % n;
  const double from = phases[before] - (before > k ? 1.0 : 0.0);
  const double to = phases[after] + (after < k ? 1.0 : 0.0);
  const double along = (phases[k] - from) / (to - from);
  return std::abs(track[k] - (track[before] + along * (track[after] - track[before])));
}

// Each keyframed joint's angle at each keyframe, rad, in its range.
std::vector<std::vector<double>> keyframe_tracks(const settings::ConfigReader& keyframes,
                                                 std::span<const std::size_t> keyed,
                                                 std::span<const hal::JointInfo> joints) {
  const std::size_t count = keyframes.size();
  std::vector<std::vector<double>> tracks(keyed.size(), std::vector<double>(count));
  for (std::size_t k = 0; k < count; ++k) {
    const settings::ConfigReader frame = keyframes[k];
    const std::vector<double> values = frame["deg"].numbers(keyed.size(), -180, 180);
    for (std::size_t c = 0; c < keyed.size(); ++c) {
      tracks[c][k] = values[c] * settings::kRadiansPerDegree;
      check_in_range(frame["deg"], joints[keyed[c]], tracks[c][k], "");
    }
  }
  return tracks;
}

// Where the paths are checked: kChecksPerInterval phases from each keyframe to the next.
std::vector<double> check_phases(const KeyframePhases& at, std::size_t count) {
  if (!at.stamped) return even_samples(count * kChecksPerInterval);
  std::vector<double> samples;
  samples.reserve(count * kChecksPerInterval);
  for (std::size_t k = 0; k < count; ++k) {
    const double from = at.phases[k];
    const double to = k + 1 < count ? at.phases[k + 1] : at.phases[0] + 1;
    for (std::size_t i = 0; i < kChecksPerInterval; ++i) {
      const double phase =
          from + (to - from) * static_cast<double>(i) / static_cast<double>(kChecksPerInterval);
      samples.push_back(phase < 1 ? phase : phase - 1);
    }
  }
  return samples;
}

// `keyframes` and `hold_deg`: the periodic interpolant of each keyframed joint.
std::unique_ptr<motion::CyclicMotion> load_keyframes(const settings::ConfigReader& root,
                                                     std::span<const hal::JointInfo> joints,
                                                     std::span<const MotionLimits> limits,
                                                     double period, Fingerprint& fingerprint) {
  settings::allow_only(root, kKeyframedFileKeys);
  const std::vector<std::size_t> keyed = keyframed_joints(root["joints"], joints);
  const std::vector<double> held = held_angles(root["hold_deg"], keyed, joints,
                                               "is keyframed (in `joints`): it cannot be held too");
  const settings::ConfigReader keyframes = root["keyframes"];
  keyframes.require_sequence();
  const std::size_t count = keyframes.size();
  if (count == 0) keyframes.fail("expected at least one keyframe");
  const KeyframePhases at = keyframe_phases(root, keyframes);
  const std::vector<std::vector<double>> tracks = keyframe_tracks(keyframes, keyed, joints);

  std::vector<motion::JointPath> paths;
  paths.reserve(joints.size());
  for (std::size_t j = 0; j < joints.size(); ++j) {
    fingerprint.add(joints[j].name);
    const auto column = std::find(keyed.begin(), keyed.end(), j);
    if (column == keyed.end()) {
      fingerprint.add(held[j]);
      paths.emplace_back(held[j]);
      continue;
    }
    const std::vector<double>& track = tracks[static_cast<std::size_t>(column - keyed.begin())];
    for (const double value : track) fingerprint.add(value);
    if (!at.stamped) {
      paths.emplace_back(track);
      continue;
    }
    for (const double phase : at.phases) fingerprint.add(phase);
    paths.emplace_back(at.phases, track);
  }
  auto motion = std::make_unique<motion::KeyframedMotion>(std::move(paths), period);
  // The worst of a path is blamed on the keyframe near its interval that is furthest off its
  // neighbours (a spike's own line, not its neighbour's).
  const std::vector<double> samples = check_phases(at, count);
  const std::vector<double> phases = at.stamped ? at.phases : even_samples(count);
  const EntryOf off_its_neighbours = [&](std::size_t sample, std::size_t joint) {
    const std::size_t column =
        static_cast<std::size_t>(std::find(keyed.begin(), keyed.end(), joint) - keyed.begin());
    // The interval's keyframes and one beside each: a spline rings an interval on from a spike.
    const std::size_t k = sample / kChecksPerInterval;
    std::size_t blamed = k;
    for (const std::size_t step : {count - 1, std::size_t{1}, std::size_t{2}}) {
      const std::size_t candidate = (k + step) % count;
      if (off_neighbours(tracks[column], phases, candidate) >
          off_neighbours(tracks[column], phases, blamed)) {
        blamed = candidate;
      }
    }
    return keyframes[blamed]["deg"];
  };
  check_paths(*motion, samples, keyed, joints, limits, off_its_neighbours,
              "a keyframe far off its neighbours, or a jump?");
  return motion;
}

// The shapes' parameters per joint under `joints` ({joint: {rest_deg: .., ...}}), converted as
// the config's `motion` section converted them before motion files (deg * kRadiansPerDegree, in
// the same ranges), so the shapes reproduce the paper's experiments to the last digit. A joint
// not named is at 0 and still.
enum class Shape : std::uint8_t { kKeyframes, kRaisedCosine, kTwoHarmonics };

std::unique_ptr<motion::CyclicMotion> load_shape(Shape shape, const settings::ConfigReader& root,
                                                 std::span<const hal::JointInfo> joints,
                                                 std::span<const MotionLimits> limits,
                                                 double period, Fingerprint& fingerprint) {
  settings::allow_only(root, kShapedFileKeys);
  const settings::ConfigReader map = root["joints"];
  map.require_map();
  const std::size_t n = joints.size();
  std::vector<double> rest(n, 0.0), amplitude(n, 0.0);
  std::vector<motion::TwoHarmonicsMotion::JointWave> waves(n);
  std::vector<std::size_t> named;
  std::vector<std::string> names(n);  // as the file spells them
  for (const std::string& name : map.keys()) {
    const settings::ConfigReader entry = map[name];
    const std::size_t j = joint_index(joints, entry, name);
    named.push_back(j);
    names[j] = name;
    if (shape == Shape::kRaisedCosine) {
      RaisedCosineJoint parameters;
      settings::read_fields(entry, parameters);
      rest[j] = parameters.rest;
      amplitude[j] = parameters.amplitude;
    } else {
      TwoHarmonicsJoint parameters;
      settings::read_fields(entry, parameters);
      rest[j] = parameters.rest;
      waves[j] = parameters.wave();
    }
    check_in_range(entry["rest_deg"].defined() ? entry["rest_deg"] : entry, joints[j], rest[j],
                   "rest at ");
  }
  for (std::size_t j = 0; j < n; ++j) {
    fingerprint.add(joints[j].name);
    fingerprint.add(rest[j]);
    fingerprint.add(amplitude[j]);
    fingerprint.add(waves[j].first);
    fingerprint.add(waves[j].second);
    fingerprint.add(waves[j].shift);
  }
  std::unique_ptr<motion::CyclicMotion> motion;
  if (shape == Shape::kRaisedCosine) {
    motion =
        std::make_unique<motion::RaisedCosineMotion>(std::move(rest), std::move(amplitude), period);
  } else {
    motion =
        std::make_unique<motion::TwoHarmonicsMotion>(std::move(rest), std::move(waves), period);
  }
  const EntryOf joint_entry = [&](std::size_t, std::size_t joint) { return map[names[joint]]; };
  check_paths(*motion, even_samples(kShapeChecks), named, joints, limits, joint_entry,
              "a smaller amplitude, or a longer period?");
  return motion;
}

}  // namespace

std::vector<double> held_angles(const settings::ConfigReader& hold,
                                std::span<const std::size_t> moved,
                                std::span<const hal::JointInfo> joints,
                                std::string_view moved_why) {
  std::vector<double> held(joints.size(), 0.0);
  for (const std::string& name : hold.defined() ? hold.keys() : std::vector<std::string>{}) {
    const std::size_t j = joint_index(joints, hold[name], name);
    if (std::find(moved.begin(), moved.end(), j) != moved.end()) {
      hold[name].fail("joint '" + name + "' " + std::string(moved_why));
    }
    held[j] = hold[name].number(-180, 180) * settings::kRadiansPerDegree;
    check_in_range(hold[name], joints[j], held[j], "held at ");
  }
  return held;
}

LoadedMotion load_motion_file(const std::filesystem::path& file,
                              std::span<const hal::JointInfo> joints,
                              std::span<const MotionLimits> limits, double period_s,
                              const std::filesystem::path& robot_urdf) {
  const std::unique_ptr<settings::Document> document = settings::Document::load(file);
  const settings::ConfigReader root(document->section(""), "");
  const std::size_t kind =
      root["shape"].choice_or(0, {"keyframes", "raised_cosine", "two_harmonics", "gait"});
  Fingerprint fingerprint;
  if (kind == 3) {  // a walk: its period is two of its steps (config/gait_file.hpp)
    std::unique_ptr<motion::CyclicMotion> gait = load_gait(
        root, joints, limits, period_s, robot_urdf, [&](double value) { fingerprint.add(value); });
    return LoadedMotion{std::move(gait), fingerprint.value()};
  }
  const double period = period_s > 0 ? period_s : root["period_s"].number(0.1, 600);
  const auto shape = static_cast<Shape>(kind);
  fingerprint.add(period);
  fingerprint.add(&shape, sizeof shape);
  std::unique_ptr<motion::CyclicMotion> motion =
      shape == Shape::kKeyframes ? load_keyframes(root, joints, limits, period, fingerprint)
                                 : load_shape(shape, root, joints, limits, period, fingerprint);
  return LoadedMotion{std::move(motion), fingerprint.value()};
}

}  // namespace jointd::config
