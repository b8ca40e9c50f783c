// The learning stages of the selected joints: tables.save, tables.load and tables.reset as jobs
// over tables::LearnedTables (one learner after another through the RT thread's mailbox, each
// answered with the tick it ran at), and learning.set (on, frozen or off per joint).
#pragma once

#include <string>
#include <vector>

#include "control/dispatcher.hpp"
#include "core/control_loop.hpp"
#include "service/joint_selector.hpp"
#include "tables/learned_tables.hpp"

namespace jointd::service {

class TableService {
 public:
  TableService(core::ControlLoop& loop, tables::LearnedTables& tables,
               const JointSelector& selector);

  // tables.save (kExport), tables.load (kImport), tables.reset (kReset), of the running motion's
  // tables or those of the motion the `motion` param names.
  control::Reply table_job(tables::LearnerCall::Kind kind, const control::Params& params);
  control::Json learning_set(const control::Params& params);
  // The audit of an answered learning.set: "knee learning on -> frozen".
  static std::string learning_audit(const control::Json& params, const control::Json& result);

 private:
  // The learners of the selected joints, of `controller` only when given; none is an error.
  std::vector<tables::LearnerRef> learners(const Selection& selection,
                                           const std::string* controller) const;
  // The motion the `motion` param names (an error reply if none of the library), else the
  // running one.
  std::size_t motion_of(const control::Params& params) const;

  core::ControlLoop& loop_;
  tables::LearnedTables& tables_;
  const JointSelector& selector_;
};

}  // namespace jointd::service
