// Progress of long CLI work (collect, train, experiments, bag play). On a terminal: one bar
// redrawn in place, at most ten times a second, with the count, percentage and the time left;
// otherwise (a log file, a pipe, CI) a plain line at every tenth of the work, so logs stay
// readable and greppable.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

namespace roachlab::runtime {

class Progress {
 public:
  // `total` 0: unknown (the bar shows the count only). `terminal`: as isatty(out), unless given.
  Progress(std::string label, std::size_t total, std::FILE* out = stdout);
  Progress(std::string label, std::size_t total, std::FILE* out, bool terminal);
  ~Progress();  // finish() if it was not called
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void update(std::size_t done, std::string_view note = {});
  // On a terminal, the completed bar (once); in a log nothing: the caller's summary follows.
  void finish(std::string_view note = {});
  bool terminal() const { return terminal_; }

 private:
  void draw(std::size_t done, std::string_view note, bool final);

  std::string label_;
  std::size_t total_;
  std::FILE* out_;
  bool terminal_;
  bool finished_ = false;
  std::size_t done_ = 0;
  std::size_t last_tenth_ = 0;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace roachlab::runtime
