#include "board_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "can_test_support.hpp"

extern char** environ;

namespace jointd::can_test {

BoardProcess::BoardProcess(const std::filesystem::path& config, const BusUnderTest& bus,
                           int socket_fd) {
  int control[2], ready[2];
  if (::pipe(control) != 0 || ::pipe(ready) != 0) throw std::runtime_error("pipe");
  // The qemu guest has the binaries elsewhere than the build tree.
  const char* from_environment = std::getenv("JOINTD_CAN_BOARD_SIM");
  const std::string program = from_environment ? from_environment : JOINTD_CAN_BOARD_SIM;
  std::vector<std::string> args = {program, "--config", config.string(), "--idle-period",
                                   std::to_string(bus.board_idle_period_s)};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, control[0], 0);
  posix_spawn_file_actions_adddup2(&actions, ready[1], 1);
  if (bus.interface.empty()) {
    posix_spawn_file_actions_adddup2(&actions, socket_fd, 3);
    args.insert(args.end(), {"--socket-fd", "3"});
  } else {
    args.insert(args.end(), {"--interface", bus.interface});
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int spawned = posix_spawn(&pid_, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(control[0]);
  ::close(ready[1]);
  control_ = control[1];
  if (spawned != 0) throw std::runtime_error("cannot start " + program);
  // Wait for "ready": the board process has its bus open.
  pollfd readable{ready[0], POLLIN, 0};
  char text[16] = {};
  const bool up = ::poll(&readable, 1, 30'000) == 1 && ::read(ready[0], text, sizeof text - 1) > 0;
  ::close(ready[0]);
  if (!up || std::string(text).rfind("ready", 0) != 0)
    throw std::runtime_error("board process did not start");
}

BoardProcess::~BoardProcess() {
  send("quit");
  ::close(control_);
  int status = 0;
  ::waitpid(pid_, &status, 0);
}

void BoardProcess::send(const std::string& line) {
  const std::string text = line + "\n";
  ASSERT_EQ(::write(control_, text.data(), text.size()), static_cast<ssize_t>(text.size()));
}

void BoardProcessTest::SetUp() {
  ::signal(SIGPIPE, SIG_IGN);
  bus_ = bus_under_test();
  dir_ = std::filesystem::temp_directory_path() /
         ("jointd-can-" + std::to_string(::getpid()) + "-" +
          ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::create_directories(dir_);
  YAML::Node root;
  root["hal"] = guroo_hal(
      "socketcan", "{socketcan: {interface: " +
                       (bus_.interface.empty() ? std::string("socketpair") : bus_.interface) +
                       ", reply_timeout_s: " + std::to_string(bus_.reply_timeout_s) +
                       "}, can_sim: {inner: mock, watchdog_ticks: " +
                       std::to_string(bus_.watchdog_ticks) + "}}");
  const std::filesystem::path config = dir_ / "boards.yaml";
  std::ofstream(config) << root;

  int host_end = -1, board_end = -1;
  socketcan::TransportFactory open_bus;
  if (bus_.interface.empty()) {
    std::tie(host_end, board_end) = socketcan::make_frame_socketpair();
    open_bus = [host_end](const hal::HalConfig&, const socketcan::HostSettings&) {
      return socketcan::adopt_frame_socket(host_end);
    };
    // The board's end must survive exec: the spawn's dup2 to fd 3 clears close-on-exec.
  }
  boards_ = std::make_unique<BoardProcess>(config, bus_, board_end);
  if (board_end >= 0) ::close(board_end);

  backend_ = socketcan::make_socketcan_backend(open_bus, false);
  const YAML::Node loaded = YAML::LoadFile(config.string());
  backend_->configure({loaded["hal"], config.string()});
  joints_.resize(backend_->joints().size());
  health_.resize(backend_->board_count());
  frame_ = hal::StateFrame{0, joints_, health_, {}, {}};
  commands_.assign(joints_.size(), 0.0);
}

void BoardProcessTest::TearDown() {
  if (backend_) jointd::hal::disarm_now(*backend_);
  backend_.reset();
  boards_.reset();
  std::filesystem::remove_all(dir_);
}

void BoardProcessTest::arm() {
  std::string why;
  ASSERT_TRUE(jointd::hal::arm_now(*backend_, why)) << why;
}

void BoardProcessTest::tick(int count) {
  for (int i = 0; i < count; ++i) {
    backend_->read(frame_);
    backend_->write(hal::CommandFrame{commands_});
    backend_->advance();
  }
  backend_->read(frame_);
}

bool BoardProcessTest::any_fault_seen() const {
  for (const hal::BoardHealth& board : health_) {
    if (board.stale_ticks > 0 || (board.fault_bits & ~socketcan::kHostErrorPassive) != 0) {
      return true;
    }
  }
  return false;
}

bool BoardProcessTest::every_replying_board_disarmed() const {
  for (const hal::BoardHealth& board : health_) {
    if (board.stale_ticks == 0 && board.armed) return false;
  }
  return true;
}

bool BoardProcessTest::every_board_armed() const {
  for (const hal::BoardHealth& board : health_) {
    if (!board.online || !board.armed) return false;
  }
  return true;
}

void BoardProcessTest::expect_safe_and_recovered(const std::string& fault) {
  arm();
  commands_[joint_index(*backend_, "l_knee_pitch")] = 3.0;
  tick(10);
  ASSERT_TRUE(every_board_armed()) << fault;
  const auto before = backend_->counters();
  boards_->send(fault);
  // The line reaches the board process within its 10 ms control period: wait for the first sign.
  const int seen = ticks_until([this] { return any_fault_seen(); }, 2000);
  ASSERT_GT(seen, 0) << fault << ": never seen";
  const int safe = ticks_until(
      [this] {
        return backend_->mode() != socketcan::HostMode::kArmed && every_replying_board_disarmed();
      },
      2);
  EXPECT_GT(safe, 0) << fault << ": not safe within 2 ticks of the first sign";
  EXPECT_GT(backend_->counters().safe_entries, before.safe_entries) << fault;
  const int back = ticks_until(
      [this] { return backend_->mode() == socketcan::HostMode::kArmed && every_board_armed(); },
      5000);
  EXPECT_GT(back, 0) << fault << ": not back after recovery";
  EXPECT_GT(backend_->counters().recoveries, before.recoveries) << fault;
  for (const hal::JointState& joint : joints_) EXPECT_TRUE(joint.valid) << fault;
}

// The tests every bus runs.

TEST_F(BoardProcessTest, ArmsAndExchangesEveryTick) {
  const std::size_t knee = joint_index(*backend_, "l_knee_pitch");
  arm();
  commands_[knee] = 12.0;
  tick(250);
  EXPECT_EQ(backend_->mode(), socketcan::HostMode::kArmed);
  EXPECT_TRUE(every_board_armed());
  EXPECT_GT(joints_[knee].position, 0.1) << "the mock knee moved under 12 V";
  EXPECT_GT(joints_[knee].velocity, 0.5);
  const socketcan::HostCounters counters = backend_->counters();
  EXPECT_EQ(counters.safe_entries, 0u);
  EXPECT_EQ(counters.corrupt_frames, 0u);
  EXPECT_EQ(counters.unknown_frames, 0u);
  EXPECT_EQ(counters.sends_dropped, 0u);
}

TEST_F(BoardProcessTest, BoardSilence) {
  expect_safe_and_recovered("silence 2 20");
}
TEST_F(BoardProcessTest, LateReplies) {
  expect_safe_and_recovered("late 1 20 3");
}
TEST_F(BoardProcessTest, CorruptFrames) {
  expect_safe_and_recovered("corrupt 0 20");
}
TEST_F(BoardProcessTest, FrozenSequenceEcho) {
  expect_safe_and_recovered("frozen 3 20");
}
TEST_F(BoardProcessTest, BoardFault) {
  expect_safe_and_recovered("latch 5 20 4");
}
TEST_F(BoardProcessTest, BusOffErrorFrame) {
  expect_safe_and_recovered("bus_off 20");
}

TEST_F(BoardProcessTest, BusOffEndedByDownUp) {
  expect_safe_and_recovered("bus_off_quiet 20");  // no restart frame: the answers tell
}

TEST_F(BoardProcessTest, ADuplicatedStatusIsCountedAndTheVelocityStaysFinite) {
  const std::size_t knee = joint_index(*backend_, "l_knee_pitch");
  arm();
  commands_[knee] = 3.0;
  tick(10);
  boards_->send("duplicate 1 40");
  ASSERT_GT(ticks_until([this] { return backend_->counters().duplicate_replies > 0; }, 2000), 0);
  for (int i = 0; i < 20; ++i) {
    tick();
    ASSERT_TRUE(std::isfinite(joints_[knee].velocity));
  }
  EXPECT_EQ(backend_->mode(), socketcan::HostMode::kArmed);
  EXPECT_EQ(backend_->counters().safe_entries, 0u);
}

TEST_F(BoardProcessTest, ANoReadingMakesThatJointInvalidWhileItsBoardRunsOn) {
  const std::size_t knee = joint_index(*backend_, "l_knee_pitch");
  const std::size_t ankle = joint_index(*backend_, "l_ankle_pitch");
  arm();
  tick(10);
  boards_->send("no_reading 1 40 0");
  ASSERT_GT(ticks_until([&] { return !joints_[knee].valid; }, 2000), 0);
  EXPECT_TRUE(joints_[ankle].valid);
  EXPECT_EQ(backend_->mode(), socketcan::HostMode::kArmed);
  EXPECT_GT(backend_->counters().missing_readings, 0u);
  EXPECT_GT(ticks_until([&] { return joints_[knee].valid; }, 2000), 0) << "valid again";
}

TEST_F(BoardProcessTest, AStalledHostTripsTheBoardWatchdogs) {
  arm();
  tick(10);
  // The host stops sending for a good many board periods; the boards latch on their own.
  ::usleep(static_cast<useconds_t>(bus_.board_idle_period_s * bus_.watchdog_ticks * 4 * 1e6));
  tick();
  bool watchdog = false;
  for (const hal::BoardHealth& board : health_) {
    watchdog |= (board.fault_bits & socketcan::kHostBoardFault) != 0;
  }
  EXPECT_TRUE(watchdog);
  EXPECT_NE(backend_->mode(), socketcan::HostMode::kArmed);
  const int back = ticks_until(
      [this] { return backend_->mode() == socketcan::HostMode::kArmed && every_board_armed(); },
      5000);
  EXPECT_GT(back, 0) << "cleared and re-armed";
}

}  // namespace jointd::can_test
