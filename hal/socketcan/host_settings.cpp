#include <jointd/settings/read_fields.hpp>
#include <jointd/socketcan/host_settings.hpp>

#include <algorithm>
#include <string_view>
#include <vector>

namespace jointd::socketcan {

namespace {

static_assert(settings::has_field<HostSettings>("interface"));

std::vector<std::string_view> allowed_keys(bool with_interface) {
  std::vector<std::string_view> keys = settings::declared_keys<HostSettings>({});
  if (!with_interface) std::erase(keys, std::string_view("interface"));
  return keys;
}

}  // namespace

HostSettings parse_host_settings(const settings::ConfigSource& source, bool with_interface) {
  const settings::ConfigReader section = settings::ConfigReader(source)["socketcan"];
  const double period = settings::ConfigReader(source)["period_s"].number(1e-4, 1.0);
  // The socketcan backend needs the section (for its interface); can_sim may leave it out.
  if (with_interface || section.defined()) section.allow_only(allowed_keys(with_interface));
  if (with_interface && section["interface"].text().empty())
    section["interface"].fail("expected a CAN interface name, found ''");
  // The rules of the period, before the declared ranges so their message names the period.
  section["arm_timeout_s"].number_or(period, period, 60.0);
  HostSettings s;
  s.reply_timeout_s = std::min(s.reply_timeout_s, period);
  settings::read_fields(section, s);
  if (s.velocity_filter <= 0) section["velocity_filter"].fail("expected a filter gain above 0");
  return s;
}

}  // namespace jointd::socketcan
