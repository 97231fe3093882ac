// The CSV contract: header, bit-exact round trip, errors naming file and line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>
#include <vector>

#include "dsr/core/trajectory.hpp"
#include "expect_text.hpp"
#include "temp_dir.hpp"

namespace dsr::test {
namespace {

std::uint64_t Bits(double value) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof value);
  return bits;
}

// Three agents; the values are laid out over the rows and columns in turn.
Trajectory TrajectoryOf(double dt, const std::vector<double>& values) {
  Trajectory t;
  t.dt = dt;
  const size_t rows = values.size();
  for (size_t k = 0; k < rows; ++k) {
    t.zs.push_back(values[(k + 1) % rows]);
    t.z.push_back({values[k], values[(k + 2) % rows], -values[(k + 3) % rows]});
  }
  return t;
}

std::string CsvText(const Trajectory& t) {
  std::ostringstream out;
  WriteCsv(t, out);
  return out.str();
}

void ExpectRoundTripsBitExactly(const Trajectory& original) {
  const TempDir dir;
  const std::string path = dir.Write("trajectory.csv", CsvText(original));
  const Trajectory read = ReadCsv(path);
  EXPECT_EQ(Bits(read.dt), Bits(original.dt));
  ASSERT_EQ(read.z.size(), original.z.size());
  ASSERT_EQ(read.zs.size(), original.zs.size());
  for (size_t k = 0; k < original.z.size(); ++k) {
    EXPECT_EQ(Bits(read.zs[k]), Bits(original.zs[k])) << "zs at k = " << k;
    ASSERT_EQ(read.z[k].size(), original.z[k].size());
    for (size_t i = 0; i < original.z[k].size(); ++i)
      EXPECT_EQ(Bits(read.z[k][i]), Bits(original.z[k][i]))
          << "z" << i + 1 << " at k = " << k << ": wrote " << original.z[k][i] << ", read "
          << read.z[k][i];
  }
}

TEST(Csv, HeaderIsExact) {
  const Trajectory t = TrajectoryOf(0.5, {1.0, 2.0, 3.0, 4.0});
  const std::string text = CsvText(t);
  EXPECT_EQ(text.substr(0, text.find('\n')), "step,t,zs,z1,z2,z3");
  EXPECT_EQ(CsvHeader(1), "step,t,zs,z1");
  EXPECT_EQ(CsvHeader(12).substr(CsvHeader(12).size() - 8), ",z11,z12");
  // k, t = k dt, zs, z1..zn; one line per step.
  EXPECT_TRUE(Contains(text, "\n2,1,4,3,1,-2\n"));
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 5);
}

TEST(Csv, RoundTripsNormalDoublesBitExactly) {
  ExpectRoundTripsBitExactly(TrajectoryOf(
      0.1, {0.1, 1.0 / 3.0, 1e-300, -0.0, 0.0, 2.0 / 3.0, std::numeric_limits<double>::max(),
            std::numeric_limits<double>::lowest(), std::numeric_limits<double>::min(),
            std::numeric_limits<double>::epsilon(), 123456789.123456789, -7.5131e-4, 1e22,
            0.30000000000000004}));
}

// %.17g prints subnormals like any other double; reading them back must work too.
TEST(Csv, RoundTripsSubnormalDoublesBitExactly) {
  ExpectRoundTripsBitExactly(TrajectoryOf(
      7.5131e-4, {5e-324, 1e-310, std::numeric_limits<double>::denorm_min(), -2.5e-320, 0.5}));
}

TEST(Csv, ReadErrorsNameFileAndLine) {
  const TempDir dir;
  struct Bad {
    const char* text;
    const char* where_and_what;  ///< after the path
  };
  const Bad cases[] = {
      {"k,t,zs,z1\n", ":1: expected header step,t,zs,z1,..."},
      {"step,t,zs,z1,z3\n", ":1: malformed header"},
      {"step,t,zs,z1\n0,0,0,0\n1,0.1,0\n", ":3: expected 4 columns"},
      {"step,t,zs,z1\n0,0,0,0\n2,0.1,0,0\n", ":3: step out of order"},
      {"step,t,zs,z1\n0,0,0,zero\n", ":2: bad number 'zero'"},
      // Found by fuzz/trajectory_csv_fuzz: a CR of a CRLF file went into the message.
      {"step,t,zs,z1\n0,0,0,0\r\n", ":2: bad number '0\\r'"},
  };
  int index = 0;
  for (const Bad& c : cases) {
    const std::string path = dir.Write("bad" + std::to_string(index++) + ".csv", c.text);
    EXPECT_TRUE(Contains(InvalidArgumentMessage([&] { ReadCsv(path); }), path + c.where_and_what));
  }
}

TEST(WriteFileAtomically, WritesAndLeavesNoPartialFile) {
  const TempDir dir;
  const std::string path = dir.File("out.txt");
  WriteFileAtomically(path, [](std::ostream& out) { out << "hello\n"; });
  EXPECT_EQ(ReadFile(path), "hello\n");
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(std::filesystem::path(path).parent_path()))
    files.push_back(entry.path().filename().string());
  EXPECT_EQ(files, std::vector<std::string>{"out.txt"}) << "the temporary is left behind";
  EXPECT_THROW(WriteFileAtomically(dir.File("no/such/dir.txt"), [](std::ostream&) {}),
               std::runtime_error);
}

// The names in `dir`, sorted.
std::vector<std::string> Listing(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(CsvFile, RowByRowIsWriteCsvByteForByteOnceCommitted) {
  const TempDir dir;
  const Trajectory t = TrajectoryOf(7.5131e-4, {0.1, 1.0 / 3.0, -2.5e-300, 4.9e-324, 0.02, 1e300, -0.0, 0.75, 3.25});
  const std::string path = dir.File("trajectory.csv");
  {
    CsvFile csv(path, t.agents());
    for (long long k = 0; k <= t.steps(); ++k) {
      csv.Append(k, t.dt, t.zs[static_cast<size_t>(k)], t.z[static_cast<size_t>(k)]);
      EXPECT_THROW(ReadFile(path), std::runtime_error) << "nothing under the path before Commit";
    }
    csv.Commit();
  }
  std::ostringstream expected;
  WriteCsv(t, expected);
  EXPECT_EQ(ReadFile(path), expected.str());
  EXPECT_EQ(Listing(dir.path()), std::vector<std::string>{"trajectory.csv"}) << "no temporary left";
}

TEST(CsvFile, NeverCommittedLeavesNothing) {
  const TempDir dir;
  {
    CsvFile csv(dir.File("trajectory.csv"), 2);
    csv.Append(0, 0.001, 0.0, {0.0, 0.0});
  }
  EXPECT_TRUE(Listing(dir.path()).empty());
}

TEST(CsvFile, CommittedWithoutRowsIsTheHeader) {
  const TempDir dir;
  CsvFile csv(dir.File("trajectory.csv"), 2);
  csv.Commit();
  EXPECT_EQ(ReadFile(dir.File("trajectory.csv")), CsvHeader(2) + "\n");
  EXPECT_THROW(CsvFile(dir.File("no/such/dir.csv"), 2).Commit(), std::runtime_error);
}

}  // namespace
}  // namespace dsr::test
