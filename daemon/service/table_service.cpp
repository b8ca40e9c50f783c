#include "service/table_service.hpp"

#include <fmt/format.h>
#include <jointd/settings/spelling.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>

#include "service/service_support.hpp"

namespace jointd::service {

// The methods speak the control protocol's vocabulary (Json, RpcError, its error codes).
using namespace control;  // NOLINT(google-build-using-namespace)

namespace {

using Kind = tables::LearnerCall::Kind;

// "knee fam", for messages.
std::string learner_name(tables::LearnedTables& tables, tables::LearnerRef learner) {
  return fmt::format("{} {}", tables.gateway().joint_name(learner),
                     tables.gateway().instance(learner).descriptor().name);
}

// One table operation on a list of learners, one after another: polled by the control server
// until every learner is done; a failure names the learners already done.
class TableJob {
 public:
  TableJob(tables::LearnedTables& tables, Kind kind, std::size_t motion,
           std::vector<tables::LearnerRef> learners, std::vector<std::vector<std::byte>> blobs)
      : tables_(tables),
        kind_(kind),
        motion_(motion),
        learners_(std::move(learners)),
        blobs_(std::move(blobs)) {}

  std::optional<Json> poll() {
    for (;;) {
      if (!call_) {
        if (next_ == learners_.size()) {
          return Json{{"motion", tables_.gateway().motion_name(motion_)}, {"tables", done_}};
        }
        start(learners_[next_]);
      }
      if (!call_->poll()) {
        if (std::chrono::steady_clock::now() < deadline_) return std::nullopt;
        throw RpcError(kTimeout,
                       fmt::format("{}: the RT thread did not serve the request within {} s",
                                   name_of(call_->learner()), kRtTimeout.count()),
                       completed());
      }
      if (!call_->ok()) throw RpcError(kRefused, call_->error(), completed());
      if (call_->kind() != kind_) {  // the export before a reset
        keep_before_reset(call_->learner());
        call_.reset();
        continue;
      }
      done_.push_back(finished(call_->learner()));
      call_.reset();
      kept_.clear();
      ++next_;
    }
  }

 private:
  void start(tables::LearnerRef learner) {
    // A reset first exports the table it replaces, to keep it as <table>.before-reset.<n>.
    const bool keep_first = kind_ == Kind::kReset && kept_.empty() && tables_.kept() &&
                            !tables_.file_of(learner, motion_).empty();
    call_ =
        tables_.gateway().start(keep_first ? Kind::kExport : kind_, learner, motion_,
                                kind_ == Kind::kImport ? std::span<const std::byte>(blobs_[next_])
                                                       : std::span<const std::byte>());
    deadline_ = std::chrono::steady_clock::now() + kRtTimeout;
  }

  // A reset goes ahead only once the table it replaces is on disk.
  void keep_before_reset(tables::LearnerRef learner) {
    try {
      kept_ = tables_.keep_before_reset(learner, motion_, call_->state());
    } catch (const std::exception& e) {
      throw RpcError(kIoError,
                     fmt::format("{}: not reset: cannot keep the table it would replace: {}",
                                 name_of(learner), e.what()),
                     completed());
    }
  }

  // The entry of a learner the RT thread has served; an export is written to its file here.
  Json finished(tables::LearnerRef learner) {
    Json entry{{"joint", tables_.gateway().joint_name(learner)},
               {"controller", tables_.gateway().instance(learner).descriptor().name},
               {"tick", call_->tick()}};
    if (kind_ != Kind::kReset) entry["file"] = tables_.file_of(learner, motion_).string();
    if (!kept_.empty()) entry["previous"] = kept_.string();
    if (kind_ == Kind::kExport) {
      try {
        tables_.write(learner, motion_, call_->state());
      } catch (const std::exception& e) {
        throw RpcError(kIoError, fmt::format("{}: {}", name_of(learner), e.what()), completed());
      }
      entry["bytes"] = call_->state().size();
    }
    return entry;
  }

  std::string name_of(tables::LearnerRef learner) const { return learner_name(tables_, learner); }
  Json completed() const { return Json{{"completed", done_}}; }

  tables::LearnedTables& tables_;
  Kind kind_;
  std::size_t motion_;  // whose tables: an index of the library
  std::vector<tables::LearnerRef> learners_;
  std::vector<std::vector<std::byte>> blobs_;  // the files to import
  std::size_t next_ = 0;
  std::unique_ptr<tables::LearnerCall> call_;
  std::filesystem::path kept_;  // where a reset kept the table it replaced
  std::chrono::steady_clock::time_point deadline_;
  Json done_ = Json::array();
};

}  // namespace

TableService::TableService(core::ControlLoop& loop, tables::LearnedTables& tables,
                           const JointSelector& selector)
    : loop_(loop), tables_(tables), selector_(selector) {}

std::vector<tables::LearnerRef> TableService::learners(const Selection& selection,
                                                       const std::string* controller) const {
  std::vector<tables::LearnerRef> found;
  for (const tables::LearnerRef& learner : tables_.gateway().learners()) {
    if (std::find(selection.joints.begin(), selection.joints.end(), learner.joint) ==
        selection.joints.end()) {
      continue;
    }
    const char* name = tables_.gateway().instance(learner).descriptor().name;
    if (controller == nullptr || *controller == name) found.push_back(learner);
  }
  if (found.empty()) {
    throw RpcError(kInvalidParams,
                   fmt::format("no learning controller{}{} on the joints selected by \"{}\"",
                               controller == nullptr ? "" : " named ",
                               controller == nullptr ? "" : *controller, selection.text));
  }
  return found;
}

// The motion `motion` names, else the one that runs (or ran last).
std::size_t TableService::motion_of(const Params& params) const {
  const std::optional<std::string> name = params.optional_string("motion");
  if (!name) return loop_.current_motion();
  const std::vector<std::string>& names = loop_.trajectory().names();
  const auto found = std::find(names.begin(), names.end(), *name);
  if (found == names.end()) {
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    throw RpcError(kInvalidParams, fmt::format("\"motion\": '{}' is not one of the motions{} ({})",
                                               *name, settings::did_you_mean(*name, names), list));
  }
  return static_cast<std::size_t>(found - names.begin());
}

Reply TableService::table_job(Kind kind, const Params& params) {
  params.allow_only({"joints", "controller", "motion"});
  const std::size_t motion = motion_of(params);
  const Json all("all");
  const Json* selector = params.find("joints");
  const std::optional<std::string> controller = params.optional_string("controller");
  const Selection selection = selector_.select(selector == nullptr ? &all : selector);
  std::vector<tables::LearnerRef> chosen = learners(selection, controller ? &*controller : nullptr);
  if (kind != Kind::kReset && !tables_.kept()) {
    throw RpcError(kUnavailable, "no state directory: set daemon.state_dir to keep learned tables");
  }
  std::vector<std::vector<std::byte>> blobs;
  if (kind == Kind::kImport) {
    for (const tables::LearnerRef& learner : chosen) {
      try {
        blobs.push_back(tables_.read(learner, motion));
      } catch (const std::exception& e) {
        throw RpcError(kIoError, fmt::format("{}: cannot load its table: {}",
                                             learner_name(tables_, learner), e.what()));
      }
    }
  }
  auto job = std::make_shared<TableJob>(tables_, kind, motion, std::move(chosen), std::move(blobs));
  return Reply::later([job] { return job->poll(); });
}

Json TableService::learning_set(const Params& params) {
  params.allow_only({"joints", "mode"});
  const std::string mode = params.string("mode");
  if (mode != "on" && mode != "frozen" && mode != "off") {
    throw RpcError(kInvalidParams,
                   fmt::format("\"mode\" must be on, frozen or off, not \"{}\"", mode));
  }
  const Selection selection = selector_.select(params.find("joints"));
  core::LearningSupervisor& supervisor = loop_.supervisor();
  Json list = Json::array();
  std::size_t last_joint = loop_.joints().size();
  for (const tables::LearnerRef& learner : learners(selection, nullptr)) {
    if (learner.joint == last_joint) continue;  // one switch per joint, whatever its learners
    last_joint = learner.joint;
    const char* previous = learning_mode(supervisor, learner.joint);
    supervisor.set_bypassed(learner.joint, mode == "off");
    supervisor.set_enabled(learner.joint, mode == "on");
    list.push_back(Json{{"joint", loop_.joints()[learner.joint].info.name},
                        {"mode", mode},
                        {"previous", previous}});
  }
  return Json{{"joints", std::move(list)}};
}

std::string TableService::learning_audit(const Json&, const Json& result) {
  std::string text;
  for (const Json& joint : result.at("joints")) {
    text += fmt::format(
        "{}{} learning {} -> {}", text.empty() ? "" : "; ", joint.at("joint").get<std::string>(),
        joint.at("previous").get<std::string>(), joint.at("mode").get<std::string>());
  }
  return text;
}

}  // namespace jointd::service
