// The source profiles Zs[k]: step, sinusoidal ramp and csv:FILE tables.
#include <gtest/gtest.h>

#include <cmath>

#include "dsr/core/profile.hpp"
#include "expect_text.hpp"
#include "temp_dir.hpp"

namespace dsr::test {
namespace {

TEST(StepProfile, ZeroAtStartThenZd) {
  const SourceProfile p = SourceProfile::FromSpec("step", 0.02, 0.25);
  EXPECT_EQ(p.kind(), SourceProfile::Kind::kStep);
  EXPECT_EQ(p.At(0, 0.1), 0.0);
  for (long long k : {1LL, 2LL, 1000LL}) EXPECT_EQ(p.At(k, 0.1), 0.02) << "k = " << k;
  EXPECT_EQ(p.Final(), 0.02);
}

TEST(RampProfile, SinusoidalAccelerationThenClamped) {
  const double zd = 0.02, dt = 0.125, ramp_time = 1.0;  // tau = k / 8 exactly
  const SourceProfile p = SourceProfile::FromSpec("ramp", zd, ramp_time);
  EXPECT_EQ(p.kind(), SourceProfile::Kind::kRamp);
  const double pi = std::acos(-1.0);
  EXPECT_EQ(p.At(0, dt), 0.0);
  EXPECT_NEAR(p.At(2, dt), zd * (0.25 - 1.0 / (2.0 * pi)), 1e-17);  // sin(pi/2) = 1
  EXPECT_NEAR(p.At(4, dt), zd * 0.5, 1e-17);                        // sin(pi) = 0
  EXPECT_NEAR(p.At(6, dt), zd * (0.75 + 1.0 / (2.0 * pi)), 1e-17);  // sin(3 pi/2) = -1
  EXPECT_NEAR(p.At(8, dt), zd, 1e-17);
  EXPECT_EQ(p.At(9, dt), p.At(8, dt));  // tau clamped at 1
  EXPECT_EQ(p.At(1000, dt), p.At(8, dt));
  EXPECT_EQ(p.Final(), zd);
  EXPECT_TRUE(Contains(InvalidArgumentMessage([] { SourceProfile::Ramp(0.02, 0.0); }),
                       "--ramp-time: must be a positive number of seconds"));
}

TEST(TableProfile, CsvFileInterpolatesAndClamps) {
  const TempDir dir;
  const std::string path = dir.Write("profile.csv",
                                     "# a comment\n"
                                     "time, value\n"
                                     "0.5, 1\n"
                                     "\n"
                                     "1.5,3\n"
                                     "2.5,-1   # trailing comment\n");
  const SourceProfile p = SourceProfile::FromSpec("csv:" + path, 0.02, 0.25);
  EXPECT_EQ(p.kind(), SourceProfile::Kind::kTable);
  const double dt = 0.25;
  EXPECT_EQ(p.At(0, dt), 1.0);   // before the first point: held
  EXPECT_EQ(p.At(2, dt), 1.0);   // t = 0.5
  EXPECT_EQ(p.At(3, dt), 1.5);   // t = 0.75, a quarter of the way to 3
  EXPECT_EQ(p.At(4, dt), 2.0);   // t = 1
  EXPECT_EQ(p.At(6, dt), 3.0);   // t = 1.5
  EXPECT_EQ(p.At(8, dt), 1.0);   // t = 2, halfway from 3 to -1
  EXPECT_EQ(p.At(10, dt), -1.0);  // t = 2.5
  EXPECT_EQ(p.At(400, dt), -1.0);  // after the last point: held
  EXPECT_EQ(p.Final(), -1.0);
}

TEST(TableProfile, InterpolatesBetweenTheLargestValuesOfOppositeSigns) {  // found by fuzzing
  const SourceProfile p = SourceProfile::ParseCsv("0,-1e308\n1,1e308\n", "wide.csv");
  EXPECT_EQ(p.At(0, 0.5), -1e308);
  EXPECT_EQ(p.At(1, 0.5), 0.0);  // was inf: 1e308 - (-1e308) overflows
  EXPECT_EQ(p.At(2, 0.5), 1e308);
  EXPECT_EQ(p.At(1, 0.25), -0.5e308);
}

TEST(TableProfile, ParseCsvNamesTheGivenFile) {
  EXPECT_EQ(InvalidArgumentMessage([] { SourceProfile::ParseCsv("0,1\n1,\x01\n", "p.csv"); }),
            "p.csv:2: bad number '\\x01'");
}

TEST(TableProfile, CsvErrorsNameFileAndLine) {
  const TempDir dir;
  struct Bad {
    const char* text;
    const char* where_and_what;  ///< after the path
  };
  const Bad cases[] = {
      {"time,value\n0,1\n1\n", ":3: expected 'time,value'"},
      {"0,1\n1,2,3\n", ":2: expected 'time,value'"},
      {"0,1\n\n1,x\n", ":3: bad number 'x'"},
      {"0,1\n1,2\n1,3\n", ":3: times must increase"},
      {"# only a comment\n", ": no (time,value) rows"},
  };
  int index = 0;
  for (const Bad& c : cases) {
    const std::string path = dir.Write("bad" + std::to_string(index++) + ".csv", c.text);
    EXPECT_TRUE(Contains(InvalidArgumentMessage([&] { SourceProfile::LoadCsv(path); }),
                         path + c.where_and_what));
  }
  EXPECT_TRUE(Contains(InvalidArgumentMessage([&] { SourceProfile::LoadCsv(dir.File("none.csv")); }),
                       dir.File("none.csv") + ": cannot open profile file"));
}

}  // namespace
}  // namespace dsr::test
