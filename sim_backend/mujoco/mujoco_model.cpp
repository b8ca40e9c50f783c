#include "mujoco_model.hpp"

#include "../src/actuators.hpp"

#include <jointd/settings/config_source.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>

#include <unistd.h>

namespace jointd::sim::mujoco {

namespace {

// Every URDF link a body of its own (fixed joints too: payloads and pushes name links), no visuals.
constexpr std::string_view kCompiler =
    R"(<mujoco><compiler discardvisual="true" fusestatic="false" strippath="false"/></mujoco>)";

std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw settings::ConfigError(file.string() + ": cannot read the robot model");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

// MuJoCo's messages run over lines ("Error: ...\nObject name = pelvis, id = 1").
std::string one_line(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  for (char& c : text) {
    if (c == '\n') c = ';';
  }
  return text;
}

// `addition` right after the first `anchor` of `text` at or beyond `from`; where it went.
std::size_t insert_after(std::string& text, std::string_view anchor, const std::string& addition,
                         std::size_t from = 0) {
  const std::size_t at = text.find(anchor, from);
  if (at == std::string::npos) {
    throw std::logic_error("mujoco model: no '" + std::string(anchor) + "' in MuJoCo's MJCF");
  }
  text.insert(at + anchor.size(), addition);
  return at + anchor.size();
}

// One file in a MuJoCo virtual file system (about 2 MB of tables: on the heap).
class VirtualFile {
 public:
  VirtualFile(const std::string& name, const std::string& text) : vfs_(std::make_unique<mjVFS>()) {
    mj_defaultVFS(vfs_.get());
    if (mj_makeEmptyFileVFS(vfs_.get(), name.c_str(), static_cast<int>(text.size())) != 0) {
      throw std::runtime_error("mujoco model: cannot make the virtual file " + name);
    }
    std::memcpy(vfs_->filedata[mj_findFileVFS(vfs_.get(), name.c_str())], text.data(), text.size());
  }
  ~VirtualFile() { mj_deleteVFS(vfs_.get()); }
  VirtualFile(const VirtualFile&) = delete;
  VirtualFile& operator=(const VirtualFile&) = delete;
  const mjVFS* get() const { return vfs_.get(); }

 private:
  std::unique_ptr<mjVFS> vfs_;
};

ModelPointer compile(const std::string& name, const std::string& text, const std::string& what) {
  const VirtualFile file(name, text);
  char error[1000] = "";
  mjModel* model = mj_loadXML(name.c_str(), file.get(), error, sizeof error);
  if (model == nullptr) {
    throw settings::ConfigError(what + ": MuJoCo refused the model: " + one_line(error));
  }
  return ModelPointer(model);
}

// The MJCF of the model MuJoCo compiled last, through a private temporary file (MuJoCo writes
// it to a file only).
std::string saved_mjcf(const mjModel* model) {
  std::string path = (std::filesystem::temp_directory_path() / "jointd-mujoco-XXXXXX").string();
  const int fd = mkstemp(path.data());
  if (fd < 0) throw std::runtime_error("mujoco model: cannot make a temporary file in " + path);
  close(fd);
  char error[1000] = "";
  const bool saved = mj_saveLastXML(path.c_str(), model, error, sizeof error) != 0;
  std::string text = saved ? read_text(path) : std::string();
  std::filesystem::remove(path);
  if (!saved)
    throw std::runtime_error("mujoco model: MuJoCo could not save its MJCF: " + one_line(error));
  return text;
}

// The URDF's values, which the MJCF holds to six digits, copied by name from the model MuJoCo
// compiled from the URDF itself.
void copy_urdf_values(const mjModel& urdf, mjModel& into) {
  for (int b = 1; b < urdf.nbody; ++b) {
    const int to = mj_name2id(&into, mjOBJ_BODY, mj_id2name(&urdf, mjOBJ_BODY, b));
    if (to < 0) throw std::logic_error("mujoco model: a body of the URDF is missing");
    std::memcpy(into.body_pos + 3 * to, urdf.body_pos + 3 * b, 3 * sizeof(mjtNum));
    std::memcpy(into.body_quat + 4 * to, urdf.body_quat + 4 * b, 4 * sizeof(mjtNum));
    std::memcpy(into.body_ipos + 3 * to, urdf.body_ipos + 3 * b, 3 * sizeof(mjtNum));
    std::memcpy(into.body_iquat + 4 * to, urdf.body_iquat + 4 * b, 4 * sizeof(mjtNum));
    std::memcpy(into.body_inertia + 3 * to, urdf.body_inertia + 3 * b, 3 * sizeof(mjtNum));
    into.body_mass[to] = urdf.body_mass[b];
    // The geoms of a body keep their order.
    for (int g = urdf.body_geomadr[b], k = 0; k < urdf.body_geomnum[b]; ++g, ++k) {
      const int h = into.body_geomadr[to] + k;
      std::memcpy(into.geom_pos + 3 * h, urdf.geom_pos + 3 * g, 3 * sizeof(mjtNum));
      std::memcpy(into.geom_quat + 4 * h, urdf.geom_quat + 4 * g, 4 * sizeof(mjtNum));
      std::memcpy(into.geom_size + 3 * h, urdf.geom_size + 3 * g, 3 * sizeof(mjtNum));
    }
  }
  for (int j = 0; j < urdf.njnt; ++j) {
    const int to = mj_name2id(&into, mjOBJ_JOINT, mj_id2name(&urdf, mjOBJ_JOINT, j));
    if (to < 0) continue;  // the free joint of a fixed base
    std::memcpy(into.jnt_pos + 3 * to, urdf.jnt_pos + 3 * j, 3 * sizeof(mjtNum));
    std::memcpy(into.jnt_axis + 3 * to, urdf.jnt_axis + 3 * j, 3 * sizeof(mjtNum));
  }
}

std::string payload_body_name(std::size_t event, const std::string& link) {
  return "jointd_payload_" + std::to_string(event) + "_" + link;
}

// The MJCF MuJoCo saved from the URDF, with what the URDF cannot say: the floor, a pinned base,
// each payload event's point masses (massless until their event) and a motor per driven joint.
// The payload events' indices into config.events go to `payload_events`.
void add_to_mjcf(std::string& mjcf, const SimConfig& config,
                 std::vector<std::size_t>& payload_events) {
  const RobotDescription& robot = config.robot;
  insert_after(mjcf, "<worldbody>",
               R"(<geom name="jointd_floor" type="plane" size="0 0 1" pos="0 0 )" +
                   number(config.contact.floor_height) + R"("/>)");
  if (config.fixed_base) {
    const std::string free = R"(<joint name=")" + robot.links.front().joint + R"(" type="free"/>)";
    const std::size_t at = mjcf.find(free);
    if (at == std::string::npos) throw std::logic_error("mujoco model: no free joint " + free);
    mjcf.erase(at, free.size());
  }
  for (std::size_t e = 0; e < config.events.size(); ++e) {
    const SimEvent& event = config.events[e];
    if (event.kind != EventKind::kPayload) continue;
    payload_events.push_back(e);
    const double share = event.payload.mass / static_cast<double>(event.payload.links.size());
    for (std::size_t link : event.payload.links) {
      const std::string& name = robot.links[link].name;
      const Vec3& p = event.payload.point;
      // A point mass: MuJoCo wants some inertia, far below any link's.
      insert_after(mjcf, ">",
                   R"(<body name=")" + payload_body_name(e, name) + R"(" pos=")" + number(p[0]) +
                       " " + number(p[1]) + " " + number(p[2]) +
                       R"("><inertial pos="0 0 0" mass=")" + number(std::max(share, 1e-6)) +
                       R"(" diaginertia="1e-12 1e-12 1e-12"/></body>)",
                   mjcf.find(R"(<body name=")" + name + R"(")"));
    }
  }
  std::string motors = "<actuator>";
  for (const JointDrive& drive : config.drives) {
    const std::string& joint = robot.links[drive.link].joint;
    motors += R"(<motor name="jointd_)" + joint + R"(" joint=")" + joint + R"("/>)";
  }
  motors += "</actuator>";
  const std::size_t end = mjcf.rfind("</mujoco>");
  if (end == std::string::npos) throw std::logic_error("mujoco model: no </mujoco> in the MJCF");
  mjcf.insert(end, motors);
}

// Each link's body and its contact spheres' geoms, checked against the description.
void index_links(const mjModel& m, const RobotDescription& robot, CompiledRobot& out) {
  for (const LinkDescription& link : robot.links) {
    const int body = mj_name2id(&m, mjOBJ_BODY, link.name.c_str());
    if (body < 0) throw std::logic_error("mujoco model: no body " + link.name);
    out.link_body.push_back(body);
    std::vector<int> geoms;
    if (static_cast<std::size_t>(m.body_geomnum[body]) != link.spheres.size()) {
      throw std::logic_error("mujoco model: link " + link.name + " has " +
                             std::to_string(m.body_geomnum[body]) + " geoms, not one a sphere");
    }
    for (std::size_t k = 0; k < link.spheres.size(); ++k) {
      const int g = m.body_geomadr[body] + static_cast<int>(k);
      const ContactSphere& sphere = link.spheres[k];
      double distance = std::abs(m.geom_size[3 * g] - sphere.radius);
      for (int a = 0; a < 3; ++a) distance += std::abs(m.geom_pos[3 * g + a] - sphere.center[a]);
      if (m.geom_type[g] != mjGEOM_SPHERE || distance > 1e-12) {
        throw std::logic_error("mujoco model: geom " + std::to_string(k) + " of " + link.name +
                               " is not the URDF's sphere");
      }
      geoms.push_back(g);
    }
    out.sphere_geom.push_back(std::move(geoms));
  }
}

// The payload events' bodies (massless from now on), the joints' motors and the floor.
void index_payloads_and_motors(mjModel& m, const SimConfig& config,
                               const std::vector<std::size_t>& payload_events, CompiledRobot& out) {
  const RobotDescription& robot = config.robot;
  for (std::size_t e : payload_events) {
    const SimEvent& event = config.events[e];
    std::vector<int> bodies;
    for (std::size_t link : event.payload.links) {
      bodies.push_back(
          mj_name2id(&m, mjOBJ_BODY, payload_body_name(e, robot.links[link].name).c_str()));
      m.body_mass[bodies.back()] = 0;  // carried from its event on
    }
    out.payload_bodies.push_back(std::move(bodies));
    out.payload_mass.push_back(event.payload.mass /
                               static_cast<double>(event.payload.links.size()));
  }
  for (const JointDrive& drive : config.drives) {
    const std::string name = "jointd_" + robot.links[drive.link].joint;
    out.joint_actuator.push_back(mj_name2id(&m, mjOBJ_ACTUATOR, name.c_str()));
  }
  out.floor_geom = mj_name2id(&m, mjOBJ_GEOM, "jointd_floor");
}

// The shared physics laws' settings: contact pairs and friction, a pinned base, the rotors'
// armature, the integrator and gravity.
void set_physics(mjModel& m, const SimConfig& config, const CompiledRobot& out) {
  const RobotDescription& robot = config.robot;
  // Contacts of the foot spheres with the floor only, as in the Simbody model.
  for (int g = 0; g < m.ngeom; ++g) {
    const bool floor = g == out.floor_geom;
    m.geom_contype[g] = floor ? 0 : 1;
    m.geom_conaffinity[g] = floor ? 1 : 0;
    m.geom_friction[3 * g] = config.contact.static_friction;
  }
  if (config.fixed_base) {
    const int base = out.link_body.front();
    m.body_pos[3 * base] = m.body_pos[3 * base + 1] = 0;
    m.body_pos[3 * base + 2] = config.contact.floor_height + config.base_height;
    const mjtNum level[4] = {1, 0, 0, 0};
    std::memcpy(m.body_quat + 4 * base, level, sizeof level);
  }
  for (std::size_t j = 0; j < config.drives.size(); ++j) {
    const int joint = mj_name2id(&m, mjOBJ_JOINT, robot.links[config.drives[j].link].joint.c_str());
    m.dof_armature[m.jnt_dofadr[joint]] = joint_armature(config, j);
  }
  m.opt.integrator = mjINT_EULER;
  m.opt.gravity[0] = m.opt.gravity[1] = 0;
  m.opt.gravity[2] = -config.gravity;
  m.opt.disableflags |= mjDSBL_LIMIT;  // the joint stops are the shared law's
}

}  // namespace

CompiledRobot compile_robot(const SimConfig& config) {
  const RobotDescription& robot = config.robot;
  const std::string file = robot.file.string();

  std::string urdf = read_text(robot.file);
  const std::size_t tag = urdf.find("<robot");
  if (tag == std::string::npos) throw settings::ConfigError(file + ": not a URDF (no <robot>)");
  insert_after(urdf, ">", std::string(kCompiler), tag);

  // MuJoCo compiles one model at a time and saves the last one it compiled.
  static std::mutex compiling;
  const std::lock_guard lock(compiling);
  const ModelPointer from_urdf = compile(robot.file.filename().string(), urdf, file);
  std::string mjcf = saved_mjcf(from_urdf.get());

  std::vector<std::size_t> payload_events;
  add_to_mjcf(mjcf, config, payload_events);

  CompiledRobot out;
  out.model = compile("guroo.xml", mjcf, file + " (as MJCF)");
  mjModel& m = *out.model;
  copy_urdf_values(*from_urdf, m);

  index_links(m, robot, out);
  index_payloads_and_motors(m, config, payload_events, out);
  set_physics(m, config, out);

  mjData* scratch = mj_makeData(&m);
  mj_setConst(&m, scratch);  // what MuJoCo derives from the values copied above
  mj_deleteData(scratch);
  return out;
}

}  // namespace jointd::sim::mujoco
