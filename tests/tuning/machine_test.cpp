// describe_cpuinfo on /proc/cpuinfo texts of the two machines the project ran on, and on what a
// container without one gives; cpu_description on this machine.
#include "tuning/machine.h"

#include <gtest/gtest.h>

namespace dgrl {
namespace {

TEST(Machine, DescribesTwoVcpusOfOneModel) {
  const std::string info =
      "processor\t: 0\nvendor_id\t: AuthenticAMD\ncpu family\t: 23\nmodel\t\t: 1\n"
      "model name\t: AMD EPYC\nflags\t\t: fpu avx2\n\n"
      "processor\t: 1\nvendor_id\t: AuthenticAMD\ncpu family\t: 23\nmodel\t\t: 1\n"
      "model name\t: AMD EPYC\nflags\t\t: fpu avx2\n";
  EXPECT_EQ(describe_cpuinfo(info), "AMD EPYC (family 23 model 1), 2 CPUs");
}

TEST(Machine, TellsModelsWithOneNameApart) {
  const std::string zen5 =
      "processor\t: 0\ncpu family\t: 26\nmodel\t\t: 2\nmodel name\t: AMD EPYC\n";
  EXPECT_EQ(describe_cpuinfo(zen5), "AMD EPYC (family 26 model 2), 1 CPU");
}

TEST(Machine, SaysUnknownWithoutCpuinfo) { EXPECT_EQ(describe_cpuinfo(""), "unknown CPU"); }

TEST(Machine, ThisMachineHasADescription) {
  const std::string d = cpu_description();
  EXPECT_FALSE(d.empty());
  EXPECT_NE(d.find("CPU"), std::string::npos) << d;
}

}  // namespace
}  // namespace dgrl
