#include "common/Process.h"

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>

extern char** environ;

namespace weft {

namespace {
// A process's VmHWM (kB) from its /proc status file; 0 once it has ended.
long residentPeakKiB(const std::string& statusFile) {
  std::ifstream in(statusFile);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::atol(line.c_str() + 6);
  return 0;
}
}  // namespace

ProgramRun runProgram(const std::vector<std::string>& args, bool withErrors,
                      const std::vector<std::string>& environment) {
  ProgramRun run;
  int out[2];
  if (args.empty() || ::pipe2(out, O_CLOEXEC) != 0) return run;
  std::vector<std::string> copies = args, variables = environment;
  for (char** e = environ; *e; ++e) variables.push_back(*e);  // the first of a name wins
  const auto pointers = [](std::vector<std::string>& strings) {
    std::vector<char*> out;
    for (std::string& s : strings) out.push_back(s.data());
    out.push_back(nullptr);
    return out;
  };
  std::vector<char*> argv = pointers(copies), envp = pointers(variables);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
  if (withErrors)
    posix_spawn_file_actions_adddup2(&actions, out[1], STDERR_FILENO);
  else
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t child = -1;
  run.started = ::posix_spawnp(&child, argv[0], &actions, nullptr, argv.data(), envp.data()) == 0;
  posix_spawn_file_actions_destroy(&actions);
  ::close(out[1]);
  if (run.started) {
    // The kernel's own account (wait4's ru_maxrss) would count the caller's peak too: a spawned
    // child shares the caller's memory until it runs the program. VmHWM is the program's alone.
    const std::string status = "/proc/" + std::to_string(child) + "/status";
    char buffer[4096];
    auto sampled = std::chrono::steady_clock::now() - std::chrono::seconds(1);
    for (;;) {
      pollfd ready{out[0], POLLIN, 0};
      if (::poll(&ready, 1, 20) > 0) {
        const ssize_t n = ::read(out[0], buffer, sizeof buffer);
        if (n <= 0) break;
        run.output.append(buffer, size_t(n));
      }
      if (const auto now = std::chrono::steady_clock::now();
          now - sampled >= std::chrono::milliseconds(20)) {
        run.peakMemoryKiB = std::max(run.peakMemoryKiB, residentPeakKiB(status));
        sampled = now;
      }
    }
    int exit = 0;
    ::waitpid(child, &exit, 0);
    run.status = WIFEXITED(exit) ? WEXITSTATUS(exit) : -1;
  }
  ::close(out[0]);
  return run;
}

}  // namespace weft
