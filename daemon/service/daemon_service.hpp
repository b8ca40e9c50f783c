// The control socket's methods over a running daemon (docs/control-socket.md): joints and their
// stacks, any declared controller parameter read and set (one joint, a group, or all joints with
// that controller), learning switched per joint, learned tables saved, loaded and reset, stats,
// the motion, a controlled stop, and the per-cycle RMS stream.
//
// A parameter change is validated completely — declared range, runtime changeable, a limit only
// tightened below its configured value — for every joint it names before any of them is
// published, then published through each controller's triple buffer and answered once the RT
// thread has acknowledged it, with the joint-loop tick from which it took effect.
//
// One thread calls the methods (the control server's): it is the single writer of every
// controller's parameter triple buffer.
#pragma once

#include <jointd/rt/loop_clock.hpp>

#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "control/dispatcher.hpp"
#include "core/control_loop.hpp"
#include "tables/learned_tables.hpp"

namespace jointd::service {

using control::Dispatcher;
using control::Json;
using control::Params;
using control::Reply;

using JointGroups = std::map<std::string, std::vector<std::size_t>, std::less<>>;

class DaemonService {
 public:
  DaemonService(core::ControlLoop& loop, const rt::LoopClock& clock, tables::LearnedTables& tables,
                JointGroups groups);

  void add_methods(Dispatcher& dispatcher);
  // What `stats` reports under "control" (the server's connection counts).
  void set_server_stats(std::function<Json()> source) { server_stats_ = std::move(source); }

  // The "cycle" notification of the "cycles" stream.
  Json cycle_notification(const core::CycleRecord& record) const;

 private:
  struct Selection {
    std::vector<std::size_t> joints;
    bool one_joint = false;  // named a single joint, not a group or all
    std::string text;        // as given, for messages
  };
  struct ParamRef {
    std::size_t joint = 0;
    core::ControllerInstance* stage = nullptr;
    std::size_t index = 0;  // in the controller's declared parameters
  };

  Selection select(const Json* selector) const;
  std::vector<ParamRef> find_params(const Selection& selection, std::string_view name) const;
  std::vector<tables::LearnerRef> find_learners(const Selection& selection,
                                                const std::string* controller) const;
  std::vector<core::ControllerInstance*> stages_of(std::size_t joint) const;
  const std::vector<double>& configured(const core::ControllerInstance* stage) const;
  Json describe(const ParamRef& ref, bool with_declaration) const;
  std::string learning_mode(std::size_t joint) const;

  Json joints_list() const;
  Json params_list(const Params& params) const;
  Json params_get(const Params& params) const;
  Reply params_set(const Params& params);
  Json learning_set(const Params& params);
  Reply table_job(tables::LearnerCall::Kind kind, const Params& params);
  Json stats() const;

  core::ControlLoop& loop_;
  const rt::LoopClock& clock_;
  tables::LearnedTables& tables_;
  JointGroups groups_;
  std::map<const core::ControllerInstance*, std::vector<double>> configured_;
  std::function<Json()> server_stats_;
};

}  // namespace jointd::service
