// Child processes for multi-process and system tests: spawn a real binary, read its stdout,
// wait with a timeout, kill it. A child still running when the object dies is killed.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace roachlab::test {

class ChildProcess {
 public:
  enum class Output { kInherit, kCaptureStdout, kCaptureBoth };
  // argv[0] is the executable path. kCaptureStdout pipes stdout; kCaptureBoth pipes stdout and
  // stderr into the same stream. extra_env entries are "NAME=value".
  explicit ChildProcess(const std::vector<std::string>& argv, Output output = Output::kInherit,
                        const std::vector<std::string>& extra_env = {});
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  bool running();
  // Exit code, 128+signal if killed by a signal, or -1 on timeout (the child keeps running).
  int wait(std::chrono::milliseconds timeout);
  void kill(int signal);
  // Everything the child wrote to the captured stream until it closed it (blocks until EOF).
  std::string read_all_stdout();

 private:
  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  int status_ = -1;
  bool reaped_ = false;
};

}  // namespace roachlab::test
