// JSON of a struct with declared fields (settings/fields.hpp): one object key per field, its value
// as shown (degrees for angles). `stats`, the run report and `--describe` use it, so a counter or
// a setting has one name everywhere.
#pragma once

#include <jointd/rt/latency_histogram.hpp>
#include <jointd/settings/fields.hpp>

#include <nlohmann/json.hpp>
#include <string>

namespace jointd::control {

// Adds every declared field of `values` to the object `into`.
template <class Struct>
void add_fields(nlohmann::json& into, const Struct& values) {
  settings::for_each_field<Struct>(
      [&](const auto& field) { into[std::string(field.key)] = settings::shown(field, values); });
}

template <class Struct>
nlohmann::json fields_json(const Struct& values) {
  nlohmann::json out = nlohmann::json::object();
  add_fields(out, values);
  return out;
}

// The wake-up latency summary, in microseconds.
inline nlohmann::json latency_json(const rt::LatencySummary& latency) {
  const auto us = [](std::chrono::nanoseconds ns) { return static_cast<double>(ns.count()) / 1e3; };
  return {{"samples", latency.count},
          {"p50", us(latency.p50)},
          {"p99", us(latency.p99)},
          {"p999", us(latency.p999)},
          {"max", us(latency.max)}};
}

}  // namespace jointd::control
