#include "local_daemon.hpp"

#include <jointd/hal/mock_backend.hpp>

#include <unistd.h>

#include <chrono>
#include <stdexcept>

#include "config/daemon_config.hpp"

namespace jointd::test {

namespace {

const hal::Registry& mock_only() {
  static const hal::Registry registry = [] {
    hal::Registry r;
    r.add("mock", [] { return hal::make_mock_backend(); });
    return r;
  }();
  return registry;
}

}  // namespace

LocalDaemon::LocalDaemon(const std::filesystem::path& config,
                         const std::filesystem::path& plugin_dir,
                         const std::filesystem::path& state_dir)
    : peer_{::getpid(), ::geteuid(), control::Access::kOperator, {}} {
  app::RunOptions options;
  options.config = config;
  options.plugin_dirs = {plugin_dir};
  assembly_ = app::assemble(options, mock_only());
  std::string why_not;
  if (!jointd::hal::arm_now(*assembly_.backend, why_not)) throw std::runtime_error(why_not);
  loop_ = app::build_loop(assembly_, app::loop_options(assembly_, options), *assembly_.backend);
  clock_ = std::make_unique<rt::LockstepClock>(
      std::chrono::nanoseconds(std::llround(loop_->period() * 1e9)), [] {});
  gateway_ = std::make_unique<tables::LearnerGateway>(*loop_);
  tables_ = std::make_unique<tables::LearnedTables>(*gateway_, state_dir, assembly_.motion_hashes);
  tables_->warm_start();
  gateway_->mark_running();  // tick() serves the mailbox from here on
  service_ = std::make_unique<service::DaemonService>(
      *loop_, *clock_, *tables_,
      config::parse_joint_groups(*assembly_.document, assembly_.backend->joints()));
  service_->add_methods(dispatcher_);
}

LocalDaemon::~LocalDaemon() {
  loop_->shut_down();
}

void LocalDaemon::tick(std::size_t ticks) {
  for (std::size_t i = 0; i < ticks && !loop_->finished(); ++i) loop_->tick();
}

std::string LocalDaemon::request(std::string_view line) {
  control::Exchange exchange = dispatcher_.handle(line, *this);
  while (!exchange.poll()) tick(1);
  return exchange.response();
}

control::Json LocalDaemon::call(const std::string& method, const control::Json& params) {
  control::Json message{{"jsonrpc", "2.0"}, {"id", next_id_++}, {"method", method}};
  if (!params.is_null()) message["params"] = params;
  return control::Json::parse(request(message.dump()));
}

}  // namespace jointd::test
