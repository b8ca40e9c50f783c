// The daemon's loop on a simulated robot, assembled from a config as jointd assembles it, armed,
// with a FaultyBackend tap between loop and backend that keeps the body the loop read
// (tap->base_read), and the balance estimator attached: app::build_loop, the loop jointd runs. For
// tests that tick it themselves.
#pragma once

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "app/daemon_app.hpp"
#include "backends.hpp"
#include "faulty_backend.hpp"

namespace jointd::test {

struct AssembledSimLoop {
  // `with_stabiliser`: the loop keeps the config's gait stabiliser, as the daemon's does. The
  // config file is removed once read (the tests write theirs to a temporary path).
  AssembledSimLoop(const std::filesystem::path& config, bool with_stabiliser) {
    app::RunOptions options;
    options.config = config;
    options.plugin_dirs = {JOINTD_PLUGIN_BUILD_DIR};
    assembly = app::assemble(options, app::backend_registry());
    std::filesystem::remove(config);
    std::string why;
    if (!jointd::hal::arm_now(*assembly.backend, why)) throw std::runtime_error(why);
    tap = std::make_unique<FaultyBackend>(*assembly.backend, 0);
    core::ControlLoop::Options loop_options = app::loop_options(assembly, options);
    if (!with_stabiliser) loop_options.stabiliser = {};
    loop = app::build_loop(assembly, loop_options, *tap);
  }

  app::Assembly assembly;
  std::unique_ptr<FaultyBackend> tap;
  std::unique_ptr<core::ControlLoop> loop;
};

}  // namespace jointd::test
