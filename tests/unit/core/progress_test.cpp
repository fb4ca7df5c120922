// runtime::Progress: in a log, one plain line per tenth of the work and nothing at the end (the
// caller prints its summary); on a terminal, a bar redrawn in place that ends with a newline.
#include "roachlab/runtime/progress.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

namespace {

std::string read_all(std::FILE* f) {
  std::rewind(f);
  std::string out;
  char buf[512];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0)
    out.append(buf, n);
  return out;
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1))
    ++n;
  return n;
}

TEST(Progress, InALogOneLinePerTenth) {
  std::FILE* f = std::tmpfile();
  {
    roachlab::runtime::Progress p("collect", 200, f, false);
    for (std::size_t i = 1; i <= 200; ++i)
      p.update(i);
    p.finish();
  }
  const std::string out = read_all(f);
  std::fclose(f);
  EXPECT_EQ(count(out, "\n"), 9u) << out;  // 10% .. 90%; 100% is the caller's summary
  EXPECT_NE(out.find("collect: 20/200  10%"), std::string::npos) << out;
  EXPECT_EQ(out.find('\r'), std::string::npos);
}

TEST(Progress, OnATerminalABarRedrawnInPlace) {
  std::FILE* f = std::tmpfile();
  {
    roachlab::runtime::Progress p("train", 4, f, true);
    for (std::size_t i = 1; i <= 4; ++i)
      p.update(i, "train 0.01");
    p.finish("done");
  }
  const std::string out = read_all(f);
  std::fclose(f);
  EXPECT_GE(count(out, "\r"), 2u) << out;  // the first draw and the last at least
  EXPECT_EQ(count(out, "\n"), 1u) << out;  // only the finished bar ends its line
  EXPECT_NE(out.find("[########################] 4/4 100%"), std::string::npos) << out;
  EXPECT_NE(out.find("done"), std::string::npos);
}

}  // namespace
