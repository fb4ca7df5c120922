// `roachlab bag play` moves every host-clock time of a recorded sample to now
// (dds::host_time_fields lists the fields it moves). The list must be exactly the fields whose
// comment in idl/roach.idl says "[ns, host clock]": a new time field is then either shifted or
// this test fails.
#include <gtest/gtest.h>

#include <algorithm>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "roach_idl_text.hpp"
#include "roachlab/dds/serialized.hpp"

namespace {

TEST(HostTimeFields, AreExactlyTheIdlFieldsMarkedHostClock) {
  std::set<std::string> from_idl;
  std::istringstream in{std::string(roachlab::idl::kRoachIdl)};
  const std::regex struct_re(R"(^\s*struct\s+(\w+))");
  const std::regex field_re(R"(^\s*[\w:<>, ]+\s+(\w+)\s*;\s*//.*\[ns, host clock\])");
  std::string line, current;
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, m, struct_re))
      current = m[1];
    else if (std::regex_search(line, m, field_re))
      from_idl.insert(current + "." + std::string(m[1]));
  }
  ASSERT_GE(from_idl.size(), 10u);  // the parse found the IDL's time fields
  const auto listed = roachlab::dds::host_time_fields();
  const std::set<std::string> shifted(listed.begin(), listed.end());
  EXPECT_EQ(shifted.size(), listed.size()) << "a field is listed twice";
  EXPECT_EQ(shifted, from_idl);
}

}  // namespace
