#include "roachlab/runtime/progress.hpp"

#include <unistd.h>

#include <algorithm>

namespace roachlab::runtime {

Progress::Progress(std::string label, std::size_t total, std::FILE* out)
    : Progress(std::move(label), total, out, ::isatty(::fileno(out)) == 1) {}

Progress::Progress(std::string label, std::size_t total, std::FILE* out, bool terminal)
    : label_(std::move(label)),
      total_(total),
      out_(out),
      terminal_(terminal),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() {
  if (!finished_ && terminal_)
    finish();
}

void Progress::update(std::size_t done, std::string_view note) {
  done_ = done;
  const auto now = std::chrono::steady_clock::now();
  if (terminal_) {
    if (now - last_draw_ < std::chrono::milliseconds(100) && done != total_)
      return;
    last_draw_ = now;
    draw(done, note, false);
    return;
  }
  if (total_ == 0)
    return;
  const std::size_t tenth = std::min<std::size_t>(10, done * 10 / total_);
  if (tenth > last_tenth_ && tenth < 10) {
    last_tenth_ = tenth;
    draw(done, note, false);
  }
}

void Progress::finish(std::string_view note) {
  if (finished_)
    return;
  finished_ = true;
  if (!terminal_)
    return;  // in a log the caller's own summary line follows
  draw(total_ > 0 ? std::max(done_, total_) : done_, note, true);
}

void Progress::draw(std::size_t done, std::string_view note, bool final) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::string line = label_ + ": " + std::to_string(done);
  if (total_ > 0) {
    const double f = std::min(1.0, static_cast<double>(done) / static_cast<double>(total_));
    line += "/" + std::to_string(total_);
    if (terminal_) {
      const int width = 24, filled = static_cast<int>(f * width + 0.5);
      line = label_ + " [" + std::string(static_cast<std::size_t>(filled), '#') +
             std::string(static_cast<std::size_t>(width - filled), ' ') + "] " +
             std::to_string(done) + "/" + std::to_string(total_);
    }
    char pct[48];
    if (!final && f > 0 && f < 1)
      std::snprintf(pct, sizeof pct, " %3.0f%%, %.0f s left", f * 100, elapsed * (1 - f) / f);
    else
      std::snprintf(pct, sizeof pct, " %3.0f%%, %.1f s", f * 100, elapsed);
    line += pct;
  }
  if (!note.empty()) {
    line += "  ";
    line += note;
  }
  if (terminal_) {
    // Redrawn in place; the final line stays.
    std::fprintf(out_, "\r\x1b[2K%s%s", line.c_str(), final ? "\n" : "");
  } else {
    std::fprintf(out_, "%s\n", line.c_str());
  }
  std::fflush(out_);
}

}  // namespace roachlab::runtime
