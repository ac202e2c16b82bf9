#include "process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace sdre::detail {
namespace {

using Clock = std::chrono::steady_clock;

/// posix_spawn's attributes and file actions, released however the function ends.
class SpawnSetup {
 public:
  explicit SpawnSetup(int output_fd) {
    posix_spawn_file_actions_init(&actions_);
    posix_spawnattr_init(&attributes_);
    // stdin from /dev/null (a program that waits for input would wait forever), stdout and
    // stderr into the one pipe (dup2 clears the close-on-exec flag of the copies only).
    posix_spawn_file_actions_addopen(&actions_, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_adddup2(&actions_, output_fd, STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions_, output_fd, STDERR_FILENO);
    // A process group of its own, so that a time-out kills what it started too; default signal
    // handling and no blocked signals (a host such as Python ignores SIGPIPE, which a child
    // would inherit).
    sigset_t none, defaults;
    sigemptyset(&none);
    sigemptyset(&defaults);
    sigaddset(&defaults, SIGPIPE);
    posix_spawnattr_setsigmask(&attributes_, &none);
    posix_spawnattr_setsigdefault(&attributes_, &defaults);
    posix_spawnattr_setpgroup(&attributes_, 0);
    posix_spawnattr_setflags(&attributes_, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  }
  ~SpawnSetup() {
    posix_spawn_file_actions_destroy(&actions_);
    posix_spawnattr_destroy(&attributes_);
  }
  SpawnSetup(const SpawnSetup&) = delete;
  SpawnSetup& operator=(const SpawnSetup&) = delete;
  const posix_spawn_file_actions_t* actions() const { return &actions_; }
  const posix_spawnattr_t* attributes() const { return &attributes_; }

 private:
  posix_spawn_file_actions_t actions_;
  posix_spawnattr_t attributes_;
};

int MillisecondsLeft(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  return static_cast<int>(std::clamp<long long>(left, 0, 1000));
}

/// Reads the pipe until its end or the deadline; false at the deadline.
bool ReadUntilEnd(int fd, Clock::time_point deadline, std::size_t max_output, std::string* output) {
  char buffer[4096];
  for (;;) {
    if (Clock::now() >= deadline) return false;
    pollfd p{fd, POLLIN, 0};
    const int ready = poll(&p, 1, std::max(1, MillisecondsLeft(deadline)));
    if (ready < 0 && errno != EINTR) return true;  // cannot poll: treat as the end, the wait decides
    if (ready <= 0) continue;
    const ssize_t got = read(fd, buffer, sizeof buffer);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return true;
    const std::size_t keep = std::min(static_cast<std::size_t>(got), max_output - std::min(max_output, output->size()));
    output->append(buffer, keep);
  }
}

/// Waits for the child until the deadline; false at the deadline (the child still runs).
bool WaitUntil(pid_t pid, Clock::time_point deadline, int* status) {
  auto pause = std::chrono::microseconds(200);
  for (;;) {
    const pid_t r = waitpid(pid, status, WNOHANG);
    if (r == pid) return true;
    if (r < 0 && errno != EINTR) return true;  // nothing to wait for
    if (Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(pause);
    pause = std::min(pause * 2, std::chrono::microseconds(20000));
  }
}

}  // namespace

ProgramResult RunProgram(const ProgramRun& run) {
  if (run.program.empty()) throw std::invalid_argument("RunProgram: no program given");
  if (!(run.time_limit_s > 0.0) || !std::isfinite(run.time_limit_s))
    throw std::invalid_argument("RunProgram: the time limit must be finite and > 0");
  ProgramResult result;
  int pipe_fds[2];
  if (pipe2(pipe_fds, O_CLOEXEC) != 0) {
    result.output = "cannot make a pipe: " + std::string(std::strerror(errno));
    return result;
  }
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(run.program.c_str()));
  for (const std::string& a : run.arguments) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  int spawned = 0;
  {
    const SpawnSetup setup(pipe_fds[1]);
    spawned = posix_spawnp(&pid, run.program.c_str(), setup.actions(), setup.attributes(), argv.data(), environ);
  }
  close(pipe_fds[1]);
  if (spawned != 0) {
    close(pipe_fds[0]);
    result.output = "cannot run '" + run.program + "': " + std::strerror(spawned);
    return result;
  }
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(run.time_limit_s));
  int status = 0;
  const bool in_time = ReadUntilEnd(pipe_fds[0], deadline, run.max_output, &result.output) &&
                       WaitUntil(pid, deadline, &status);
  close(pipe_fds[0]);
  if (!in_time) {
    kill(-pid, SIGKILL);  // the group: a script's children hold the pipe too
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    result.end = ProgramResult::End::kTimedOut;
    return result;
  }
  if (WIFEXITED(status)) {
    result.end = ProgramResult::End::kExited;
    result.exit_code = WEXITSTATUS(status);
  } else {
    result.end = ProgramResult::End::kSignaled;
  }
  return result;
}

}  // namespace sdre::detail
