// Small helpers of the bench and evaluation tools: command-line flags ("--name value" pairs, each
// handed to its setter), wall-clock timing, and printing a Markdown report that is also written
// to a file. Header-only so the tools need nothing else from the test support.
#pragma once

#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>

namespace roachlab::test {

// Seconds of wall time since t0.
inline double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

using FlagSetters = std::map<std::string, std::function<void(const std::string& value)>>;

// Walks argv[1..]: every argument must be a known flag followed by its value. Prints the problem
// (unknown flag, missing or unparseable value) to stderr and returns false; true when all were set.
inline bool parse_flags(int argc, char** argv, const FlagSetters& flags) {
  for (int i = 1; i < argc; ++i) {
    const std::string name = argv[i];
    const auto it = flags.find(name);
    if (it == flags.end()) {
      std::fprintf(stderr, "unknown argument %s\n", name.c_str());
      return false;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "%s needs a value\n", name.c_str());
      return false;
    }
    try {
      it->second(argv[++i]);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s %s: %s\n", name.c_str(), argv[i], e.what());
      return false;
    }
  }
  return true;
}

// Prints `md` to stdout and, when `file` is not empty, writes it there too; false when the file
// could not be written.
inline bool emit_markdown(const std::string& md, const std::string& file) {
  std::fputs(md.c_str(), stdout);
  if (file.empty())
    return true;
  std::ofstream out(file);
  out << md;
  return static_cast<bool>(out.flush());
}

}  // namespace roachlab::test
