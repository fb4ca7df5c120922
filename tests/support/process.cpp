#include "process.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <stdexcept>
#include <thread>

namespace roachlab::test {

ChildProcess::ChildProcess(const std::vector<std::string>& argv, Output output,
                           const std::vector<std::string>& extra_env) {
  const bool capture_stdout = output != Output::kInherit;
  if (argv.empty())
    throw std::invalid_argument("ChildProcess: empty argv");
  int fds[2] = {-1, -1};
  if (capture_stdout && pipe(fds) != 0)
    throw std::runtime_error("pipe failed");
  pid_ = fork();
  if (pid_ < 0)
    throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    if (capture_stdout) {
      dup2(fds[1], STDOUT_FILENO);
      if (output == Output::kCaptureBoth)
        dup2(fds[1], STDERR_FILENO);
      close(fds[0]);
      close(fds[1]);
    }
    for (const auto& kv : extra_env)
      putenv(const_cast<char*>(kv.c_str()));
    std::vector<char*> args;
    for (const auto& a : argv)
      args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    // The test may have blocked signals; the child starts with a clean mask.
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  if (capture_stdout) {
    close(fds[1]);
    stdout_fd_ = fds[0];
  }
}

ChildProcess::~ChildProcess() {
  if (!reaped_ && pid_ > 0) {
    ::kill(pid_, SIGKILL);
    waitpid(pid_, &status_, 0);
  }
  if (stdout_fd_ >= 0)
    close(stdout_fd_);
}

bool ChildProcess::running() {
  if (reaped_)
    return false;
  const pid_t r = waitpid(pid_, &status_, WNOHANG);
  if (r == pid_)
    reaped_ = true;
  return !reaped_;
}

int ChildProcess::wait(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (running()) {
    if (std::chrono::steady_clock::now() >= deadline)
      return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (WIFEXITED(status_))
    return WEXITSTATUS(status_);
  if (WIFSIGNALED(status_))
    return 128 + WTERMSIG(status_);
  return -1;
}

void ChildProcess::kill(int signal) {
  if (!reaped_ && pid_ > 0)
    ::kill(pid_, signal);
}

std::string ChildProcess::read_all_stdout() {
  std::string out;
  if (stdout_fd_ < 0)
    return out;
  char buf[4096];
  while (true) {
    const ssize_t n = read(stdout_fd_, buf, sizeof(buf));
    if (n > 0) {
      out.append(buf, static_cast<size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  return out;
}

}  // namespace roachlab::test
