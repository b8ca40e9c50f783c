// The daemon's control plane in-process, on the mock backend, with the RT loop ticked by the
// caller: the dispatcher with every method, the control loop as jointd builds it
// (app::build_loop), the learner gateway and the table files. A request waiting for the RT thread
// (a parameter's acknowledgement, a table export) gets loop ticks until it is answered —
// deterministic, so tests and the fuzzer can check exact ticks.
#pragma once

#include <jointd/rt/loop_clock.hpp>

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "app/daemon_app.hpp"
#include "control/dispatcher.hpp"
#include "core/control_loop.hpp"
#include "service/daemon_service.hpp"
#include "tables/learned_tables.hpp"

namespace jointd::test {

class LocalDaemon final : public control::Session {
 public:
  // `config` must use the mock backend; plugins are looked up in `plugin_dir`.
  LocalDaemon(const std::filesystem::path& config, const std::filesystem::path& plugin_dir,
              const std::filesystem::path& state_dir);
  ~LocalDaemon() override;

  // One request line in, its response line out ("" for notifications), the loop ticking while
  // the answer waits for it.
  std::string request(std::string_view line);
  // A request by method and params; the parsed response message.
  control::Json call(const std::string& method, const control::Json& params = nullptr);

  void tick(std::size_t ticks);
  core::ControlLoop& loop() noexcept { return *loop_; }
  tables::LearnedTables& tables() noexcept { return *tables_; }
  control::Dispatcher& dispatcher() noexcept { return dispatcher_; }
  std::vector<std::string> stream_events() { return service_->stream_events(); }
  bool subscribed() const noexcept { return subscribed_; }

  void subscribe(std::string_view stream, bool on) override { subscribed_ = on && !stream.empty(); }
  // The caller is this process, an operator unless a test makes it read-only.
  const control::Peer& peer() const override { return peer_; }
  void set_access(control::Access access) { peer_.access = access; }

 private:
  app::Assembly assembly_;
  std::unique_ptr<core::ControlLoop> loop_;
  std::unique_ptr<rt::LockstepClock> clock_;
  std::unique_ptr<tables::LearnerGateway> gateway_;
  std::unique_ptr<tables::LearnedTables> tables_;
  std::unique_ptr<service::DaemonService> service_;
  control::Dispatcher dispatcher_;
  std::int64_t next_id_ = 1;
  bool subscribed_ = false;
  control::Peer peer_;
};

}  // namespace jointd::test
