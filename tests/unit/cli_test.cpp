// dsr-sim as a user runs it: exit status, one-line errors on stderr, and its output files.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <string>
#include <vector>

#include "bad_graphs.hpp"
#include "child_process.hpp"
#include "expect_text.hpp"
#include "temp_dir.hpp"

namespace dsr::test {
namespace {

class DsrSim : public ::testing::Test {
 protected:
  ChildResult Run(std::vector<std::string> args) const {
    args.insert(args.begin(), DSR_SIM_PATH);
    const ChildResult r = RunChild(args, dir_.path());
    EXPECT_FALSE(r.timed_out) << "dsr-sim did not finish within the deadline";
    EXPECT_EQ(r.signal, 0) << "dsr-sim was killed by a signal";
    return r;
  }

  // Status 2 and exactly one line "dsr-sim: ..." on stderr containing `fragment`.
  void ExpectUsageError(const std::vector<std::string>& args, const std::string& fragment) const {
    const ChildResult r = Run(args);
    EXPECT_EQ(r.exit_status, 2) << "stderr: " << r.err;
    EXPECT_EQ(r.err.rfind("dsr-sim: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.back(), '\n');
    EXPECT_TRUE(Contains(r.err, fragment));
  }

  TempDir dir_;
};

class DsrSimBadGraph : public DsrSim, public ::testing::WithParamInterface<BadGraphCase> {};

TEST_P(DsrSimBadGraph, ExitsTwoNamingFileAndLine) {
  const BadGraphCase& c = GetParam();
  const std::string path = dir_.Write(c.name + ".graph", c.text);
  ExpectUsageError({"--graph", path, "--steps", "5"}, ExpectedMessage(c, path));
}

INSTANTIATE_TEST_SUITE_P(GraphFiles, DsrSimBadGraph, ::testing::ValuesIn(BadGraphCases()),
                         BadGraphCaseName);

TEST_F(DsrSim, MissingGraphFile) {
  const std::string path = dir_.File("missing.graph");
  ExpectUsageError({"--graph", path}, path + ": cannot open graph file");
}

TEST_F(DsrSim, UnknownOption) { ExpectUsageError({"--bogus"}, "'--bogus'"); }

TEST_F(DsrSim, BadProfile) {
  ExpectUsageError({"--profile", "wave"}, "--profile: unknown profile 'wave'");
}

TEST_F(DsrSim, GammaAboveTheBound) {
  ExpectUsageError({"--gamma", "0.3"}, "--gamma 0.3 is not below the stability bound gamma_bar = ");
}

TEST_F(DsrSim, UnstableGainsAreRefusedInOneLine) {
  ExpectUsageError({"--beta", "1.5"}, "--beta 1.5 (gamma 0.138161): the recursion's spectral radius is ");
  ExpectUsageError({"--delay-steps", "1"}, "with --delay-steps 1: the recursion's spectral radius is 1.07007 >= 1 "
                                           "(unstable); the largest stable beta for gamma 0.138161 and delay 1 is ");
}

TEST_F(DsrSim, BadDelayDistributionNamesFileAndLine) {
  const std::string path = dir_.Write("delays.txt", "0.5\n0.25\n-0.25\n");
  ExpectUsageError({"--delay-dist", path}, path + ":3: probability must be >= 0, got -0.25");
}

// A real-time run's monitor JSON as --delay-dist: tuned from its staleness histogram, and a JSON
// without one (a lockstep run's) or a malformed one refused in one line naming the file.
TEST_F(DsrSim, DelayDistributionFromAMonitorJson) {
  std::string histogram = "{\"<=-1\": 0";
  for (int s = 0; s < 32; ++s) histogram += ", \"" + std::to_string(s) + "\": " + (s == 1 ? "900" : "0");
  histogram += ", \">=32\": 0}";
  const std::string good = dir_.Write("realtime.json", "{\n  \"mode\": \"realtime\",\n  \"staleness_histogram_steps\": " +
                                                           histogram + ",\n  \"settled\": true\n}\n");
  const ChildResult r = Run({"--graph", "grid:3x3", "--beta", "0", "--steps", "1500", "--delay-dist", good, "--tune"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  // Every input one step old: the delay 1, so the radii are those of --delay-steps 1.
  EXPECT_TRUE(Contains(r.out, "delays drawn from " + good + " (mean 1 steps; radii at 1 steps)")) << r.out;
  const ChildResult fixed = Run({"--graph", "grid:3x3", "--beta", "0", "--steps", "1500", "--delay-steps", "1"});
  ASSERT_EQ(fixed.exit_status, 0) << fixed.err;
  EXPECT_TRUE(Contains(r.out, fixed.out.substr(fixed.out.find("settled at k")))) << r.out << fixed.out;

  const std::string lockstep = dir_.Write("lockstep.json", "{\n  \"n\": 9,\n  \"settled\": true\n}\n");
  ExpectUsageError({"--delay-dist", lockstep}, lockstep + ": no \"staleness_histogram_steps\" in this JSON");
  const std::string broken = dir_.Write("broken.json", "{\"staleness_histogram_steps\": {\"0\": 12, \"1\": }}");
  ExpectUsageError({"--delay-dist", broken}, broken + ": staleness_histogram_steps: \"1\": expected a count");
}

TEST_F(DsrSim, ConfigFileWithUnknownKey) {
  const std::string path = dir_.Write("run.ini", "# a run\nbeta = 0.5\n\ncolour = red\n");
  ExpectUsageError({"--config", path}, path + ":4: unknown option 'colour'");
}

// INI files fuzz/config_ini_fuzz found a crash, a hang or an unclear message for.
TEST_F(DsrSim, ConfigFileSyntaxErrorsNameTheLine) {
  struct Bad {
    const char* text;
    const char* where_and_what;  ///< after the path
  };
  const Bad cases[] = {
      {"beta = 0.5\n[]\n", ":2: malformed section, expected [name]"},  // was FILE:0:
      {"[scenario]x\n", ":1: malformed section, expected [name]"},      // was FILE:0:
      {"steps = 5\n= 3\n", ":2: expected key = value, got no key"},    // ambiguous_option escaped
      {"beta = 0.5\nbeta = 0.25\n", ":2: option 'beta' set twice (first on line 1)"},
      {"steps = %value%\n", ":1: invalid use of option 'steps'"},        // Boost's what() looped
      {"steps = many\n", ":1: the argument ('many') for option 'steps' is invalid"},
      {"graph = grid:3x3\nbeta = 0.9n\n", ":2: the argument ('0.9n') for option 'beta' is invalid: expected a number or adaptive"},
      {"run-id = a\x01\ncolour\x01 = red\n", ":2: unknown option 'colour\\x01'"},
      // Values Boost reads but a row's check rejects: the message lacked the file and line.
      {"# a flat run\ndim = 0000\n", ":2: --dim: expected 1..3, got 0"},
      {"sweep = beta=0,1\nsweep-steps = often\n", ":2: --sweep-steps often: expected fixed or auto"},
  };
  int index = 0;
  for (const Bad& c : cases) {
    const std::string path = dir_.Write("bad" + std::to_string(index++) + ".ini", c.text);
    ExpectUsageError({"--config", path}, path + c.where_and_what);
  }
}

// The command line wins over --config: its value is the one checked, and its error names no line.
TEST_F(DsrSim, ConfigFileValueOverriddenOnTheCommandLine) {
  const std::string flat = dir_.Write("flat.ini", "dim = 0\n");
  const ChildResult planar_run = Run({"--config", flat, "--dim", "2", "--zd", "1,0", "--print-dim"});
  EXPECT_EQ(planar_run.out, "2\n") << planar_run.err;
  const std::string planar = dir_.Write("planar.ini", "dim = 2\n");
  const ChildResult r = Run({"--config", planar, "--dim", "5"});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.err, "dsr-sim: --dim: expected 1..3, got 5\n");
}

TEST_F(DsrSim, ConfigFileSemicolonComments) {  // were "invalid line" errors from Boost
  const std::string path = dir_.Write("run.ini", "; the standard law\nbeta = 0\n  ; steps = 9\n"
                                                 "steps = 3 # short\n");
  const ChildResult r = Run({"--config", path, "--print-agents"});
  EXPECT_EQ(r.exit_status, 0) << r.err;
}

TEST_F(DsrSim, PercentPlaceholderOnTheCommandLine) {  // Boost's what() looped for ever
  ExpectUsageError({"--steps", "%value%"}, "invalid use of option '--steps'");
}

size_t LineCount(const std::string& text) {
  return static_cast<size_t>(std::count(text.begin(), text.end(), '\n'));
}

TEST_F(DsrSim, WritesCsvAndMetricsJson) {
  const std::string csv = dir_.File("run.csv"), json = dir_.File("run.json");
  const ChildResult r = Run({"--steps", "50", "--csv", csv, "--metrics-json", json});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const std::string table = ReadFile(csv);
  EXPECT_EQ(LineCount(table), 51u + 1u);
  EXPECT_EQ(table.substr(0, table.find('\n')).substr(0, 14), "step,t,zs,z1,z");
  EXPECT_TRUE(Contains(table, "\n50,"));
  const std::string metrics = ReadFile(json);
  for (const char* key : {"n", "gamma_bar", "gamma", "beta", "settled", "settling_steps",
                          "settling_time", "delta", "delta_star", "delta_zd"})
    EXPECT_TRUE(Contains(metrics, "\"" + std::string(key) + "\": ")) << key;
  EXPECT_TRUE(Contains(metrics, "\"n\": 25,"));
}

TEST_F(DsrSim, VectorRunWritesTheCsvContractAndTheSwarmMetrics) {
  const std::string csv = dir_.File("v.csv"), json = dir_.File("v.json"), swarm = dir_.File("s.csv");
  const ChildResult r = Run({"--graph", "grid:3x3", "--dim", "2", "--profile", "turn", "--steps", "40", "--csv", csv,
                             "--metrics-json", json, "--swarm-csv", swarm});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_TRUE(Contains(r.out, "dim = 2")) << r.out;
  EXPECT_TRUE(Contains(r.out, "heading lag")) << r.out;
  const std::string table = ReadFile(csv);
  EXPECT_EQ(LineCount(table), 41u + 1u);
  EXPECT_EQ(table.substr(0, table.find('\n')).substr(0, 30), "step,t,zs_x,zs_y,z1_x,z1_y,z2_");
  const std::string metrics = ReadFile(json);
  for (const char* key : {"\"dim\": 2,", "\"heading_lag_steps\": ", "\"turn_radius\": [", "\"formation_distortion_max\": ",
                          "\"formation_distortion_mean\": ", "\"settling_steps_y\": "})
    EXPECT_TRUE(Contains(metrics, key)) << key;
  const std::string rows = ReadFile(swarm);
  EXPECT_EQ(LineCount(rows), 41u + 1u);
  EXPECT_EQ(rows.rfind("step,t,distortion,heading_s,heading_1,", 0), 0u);
}

// --swarm-from: the swarm of a trajectory read back (a distributed run's): the same rows give the
// same swarm CSV and metrics, to the last digit, as the simulation they were written from.
TEST_F(DsrSim, SwarmFromAVectorCsvEqualsTheSwarmOfTheSimulation) {
  const std::vector<std::string> scenario{"--graph", "grid:3x3", "--dim", "2", "--profile", "turn", "--steps", "60",
                                          "--beta", "0.5"};
  const std::string csv = dir_.File("v.csv");
  std::vector<std::string> simulated = scenario;
  simulated.insert(simulated.end(), {"--csv", csv, "--swarm-csv", dir_.File("a.csv"), "--metrics-json", dir_.File("a.json")});
  ASSERT_EQ(Run(simulated).exit_status, 0);
  std::vector<std::string> read = scenario;
  read.insert(read.end(), {"--swarm-from", csv, "--swarm-csv", dir_.File("b.csv"), "--metrics-json", dir_.File("b.json")});
  const ChildResult r = Run(read);
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "heading lag")) << r.out;
  EXPECT_EQ(ReadFile(dir_.File("a.csv")), ReadFile(dir_.File("b.csv")));
  EXPECT_EQ(ReadFile(dir_.File("a.json")), ReadFile(dir_.File("b.json")));
  // Bad input: one line naming the option (and the file's line).
  ExpectUsageError({"--graph", "grid:2x2", "--dim", "2", "--profile", "turn", "--steps", "60", "--swarm-from", csv},
                   "--swarm-from " + csv + ":1: expected the header of --dim 2 on 4 agents");
  ExpectUsageError({"--graph", "grid:3x3", "--dim", "2", "--profile", "turn", "--steps", "30", "--swarm-from", csv},
                   "--swarm-from " + csv + ":33: more rows than --steps 30");
  const std::string cut = dir_.Write("cut.csv", ReadFile(csv).substr(0, ReadFile(csv).find('\n')) + "\n0,0,1\n");
  ExpectUsageError({"--graph", "grid:3x3", "--dim", "2", "--profile", "turn", "--swarm-from", cut},
                   "--swarm-from " + cut + ":2: expected 22 numbers");
  ExpectUsageError({"--swarm-from", csv}, "--swarm-from: the swarm's headings and positions need --dim 2 or 3");
}

TEST_F(DsrSim, PrintDimAndNoSweepPointsForAVectorRun) {
  ChildResult r = Run({"--dim", "3", "--zd", "1,2,3", "--print-dim"});
  EXPECT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(r.out, "3\n");
  r = Run({"--print-dim"});
  EXPECT_EQ(r.out, "1\n");
  r = Run({"--dim", "2", "--zd", "1,2", "--sweep-points"});  // what launch/run.sh asks before a run
  EXPECT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(r.out, "");
}

TEST_F(DsrSim, VectorBadInputIsOneLine) {
  ExpectUsageError({"--dim", "4"}, "--dim: expected 1..3, got 4");
  ExpectUsageError({"--dim", "2", "--zd", "0.02,0.01,0.0"}, "--zd: --dim 2 needs 2 components X,Y, got 3");
  ExpectUsageError({"--dim", "3", "--zd", "0.02,0.01"}, "--zd: --dim 3 needs 3 components X,Y,Z, got 2");
  ExpectUsageError({"--zd", "0.02,0.01"}, "--zd: 2 components given for --dim 1");
  ExpectUsageError({"--dim", "2", "--profile", "turn", "--zd", "0,0"}, "--zd: a turn needs a non-zero speed |zd|");
  ExpectUsageError({"--profile", "turn"}, "--profile turn: needs --dim 2 or 3");
  ExpectUsageError({"--swarm-csv", dir_.File("s.csv")}, "--swarm-csv: the swarm's headings and positions need --dim 2 or 3");
  ExpectUsageError({"--dim", "2", "--zd", "0.02,0", "--tune"}, "--tune: tunes the scalar law");
  ExpectUsageError({"--dim", "2", "--zd", "0.02,0", "--sweep", "beta=0,0.5", "--sweep-plot", dir_.File("s.png")},
                   "--sweep-plot: draws settling steps and Delta* of --dim 1");
  ExpectUsageError({"--dim", "2", "--zd", "0.02,0", "--sweep", "beta=0,0.5", "--csv", dir_.File("v.csv")},
                   "--sweep: a sweep writes its table");
  ExpectUsageError({"--dim", "2", "--profile", "turn", "--sweep", "turn-angle=30,x"}, "--sweep turn-angle=30,x: 'x' is not a number");
  const std::string profile = dir_.Write("p.csv", "time,x,y\n0,1,2\n0.5,3\n");
  ExpectUsageError({"--dim", "2", "--profile", "csv:" + profile}, profile + ":3: expected 'time,x,y' (3 columns for --dim 2), got 2");
}

TEST_F(DsrSim, ConfigFileEqualsTheCommandLine) {
  const std::string config = dir_.Write("run.ini", "# the standard law, briefly\nbeta = 0\n"
                                                   "steps = 30\n");
  const std::string from_file = dir_.File("file.csv"), from_args = dir_.File("args.csv");
  ASSERT_EQ(Run({"--config", config, "--csv", from_file}).exit_status, 0);
  ASSERT_EQ(Run({"--beta", "0", "--steps", "30", "--csv", from_args}).exit_status, 0);
  const std::string expected = ReadFile(from_args);
  EXPECT_EQ(LineCount(expected), 31u + 1u);
  EXPECT_EQ(ReadFile(from_file), expected);
}

TEST_F(DsrSim, PaperTableIsAtAFittedRampTimeThatSettlesAtThePapersStep) {
  const ChildResult paper = Run({"--paper"});
  ASSERT_EQ(paper.exit_status, 0) << paper.err;
  ASSERT_EQ(paper.out.rfind("Tr = ", 0), 0u) << paper.out;
  const std::string tr = paper.out.substr(5, paper.out.find(" s\n") - 5);
  EXPECT_TRUE(Contains(paper.out, "over Tr = " + tr + " s."));
  EXPECT_TRUE(Contains(paper.out, "| T_s with DSR [s] | 0.4756 | "));
  // The paper's T_s = 0.4756 s is k = 633 steps of dt; the printed Tr must give it.
  const ChildResult ramp = Run({"--profile", "ramp", "--ramp-time", tr, "--steps", "4000"});
  ASSERT_EQ(ramp.exit_status, 0) << ramp.err;
  EXPECT_TRUE(Contains(ramp.out, "settled at k = 633 ")) << "Tr = " << tr;
}

// --sweep: one line naming --sweep and the expected form, status 2, nothing written.
TEST_F(DsrSim, MalformedSweeps) {
  const std::string csv = dir_.File("sweep.csv");
  ExpectUsageError({"--sweep", "beta=0:1:0", "--sweep-csv", csv}, "--sweep beta=0:1:0: the step is 0 (expected --sweep NAME=");
  ExpectUsageError({"--sweep", "colour=1,2"}, "unknown parameter 'colour'");
  ExpectUsageError({"--sweep", "beta=1:0:0.1"}, "the step goes away from 'to'");
  ExpectUsageError({"--sweep", "beta=0,1", "--sweep", "zd=1,2", "--sweep", "gamma=0.1"}, "too many sweeps");
  ExpectUsageError({"--sweep", "graph"}, "no '='");
  ExpectUsageError({"--sweep", "beta=0,1", "--sweep-steps", "often"}, "--sweep-steps often: expected fixed or auto");
  ExpectUsageError({"--sweep", "steps=10,20", "--sweep-steps", "auto"}, "--sweep-steps auto: steps is swept");
  EXPECT_NE(access(csv.c_str(), F_OK), 0) << "a malformed sweep wrote " << csv;
}

// A CSV row per point, the first sweep outer; the metrics those of the single run of the point,
// in MetricsJson's formatting; a point that cannot run is a row with its reason.
TEST_F(DsrSim, SweepCsvRowsAreTheSingleRuns) {
  const std::string csv = dir_.File("sweep.csv");
  const ChildResult r = Run({"--graph", "grid:3x3", "--steps", "300", "--sweep", "gamma=0.1,0.9",
                             "--sweep", "beta=0,0.5", "--sweep-csv", csv});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_TRUE(Contains(r.err, "\rdsr-sim: sweep point 4 of 4: gamma=0.9 beta=0.5"));
  const std::string table = ReadFile(csv);
  ASSERT_EQ(LineCount(table), 5u) << table;
  EXPECT_EQ(table.substr(0, table.find('\n')).substr(0, 33), "gamma,beta,status,n,gamma_bar,gam");
  const std::string json = dir_.File("single.json");
  ASSERT_EQ(Run({"--graph", "grid:3x3", "--steps", "300", "--gamma", "0.1", "--beta", "0.5",
                 "--metrics-json", json}).exit_status, 0);
  const std::string metrics = ReadFile(json);
  std::string row = table.substr(table.find("\n0.1,0.5,ok,") + 1);
  row = row.substr(0, row.find('\n'));
  std::string expected = "0.1,0.5,ok";
  for (size_t at = metrics.find("\": "); at != std::string::npos; at = metrics.find("\": ", at + 1)) {
    const size_t end = metrics.find_first_of(",\n", at + 3);
    expected += "," + metrics.substr(at + 3, end - at - 3);
  }
  EXPECT_EQ(row, expected);
  EXPECT_TRUE(Contains(table, "\n0.9,0,\"--gamma 0.9 is not below the stability bound gamma_bar") ||
              Contains(table, "\n0.9,0,--gamma 0.9 is not below the stability bound gamma_bar"))
      << table;
}

// One `sweep` key of an INI file holds two sweeps; `--sweep none` turns it off; the other
// programs accept the key and ignore it (launch/run.sh hands them the same file).
TEST_F(DsrSim, SweepInAConfigFile) {
  const std::string config = dir_.Write("sweep.ini", "graph = grid:3x3\nsteps = 100\n"
                                                     "sweep = zd=1,2 beta=0,tuned\n");
  const std::string csv = dir_.File("sweep.csv");
  ChildResult r = Run({"--config", config, "--sweep-csv", csv});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(LineCount(ReadFile(csv)), 5u);
  EXPECT_TRUE(Contains(r.out, "\n2   tuned  ok      9  0.804805  53")) << r.out;
  r = Run({"--config", config, "--sweep-points"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "4\tok\t--zd\t2\t--beta\t0.8")) << r.out;
  r = Run({"--config", config, "--sweep", "none"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_TRUE(Contains(r.out, "grid:3x3: n = 9")) << r.out;
  r = Run({"--config", config, "--sweep", "none", "--sweep-points"});
  EXPECT_EQ(r.exit_status, 0);
  EXPECT_EQ(r.out, "");
}

TEST_F(DsrSim, WrittenGraphRepeatsTheRunBitForBit) {
  for (const std::string spec : {"ring:7", "torus:3x4", "geometric:30:0.35:1", "digraph:10:0.2:1"}) {
    const std::string graph = dir_.File("network.graph");
    const std::string from_spec = dir_.File("spec.csv"), from_file = dir_.File("file.csv");
    const ChildResult r = Run({"--graph", spec, "--steps", "60", "--write-graph", graph, "--csv", from_spec});
    ASSERT_EQ(r.exit_status, 0) << r.err;
    ASSERT_EQ(Run({"--graph", graph, "--steps", "60", "--csv", from_file}).exit_status, 0) << spec;
    const std::string expected = ReadFile(from_spec);
    EXPECT_EQ(LineCount(expected), 61u + 1u);
    EXPECT_EQ(ReadFile(from_file), expected) << spec;
  }
}

TEST_F(DsrSim, WriteGraphWritesNothingForABadScenarioAndNamesAnUnwritablePath) {
  const std::string graph = dir_.File("network.graph");
  ExpectUsageError({"--graph", "ring:5", "--gamma", "5", "--write-graph", graph}, "--gamma 5");
  EXPECT_THROW(ReadFile(graph), std::runtime_error);
  const std::string unwritable = dir_.File("no/such/dir.graph");
  ExpectUsageError({"--graph", "ring:5", "--write-graph", unwritable}, unwritable + ": cannot write");
}

TEST_F(DsrSim, MalformedGeneratorSpec) {
  ExpectUsageError({"--graph", "ring:2"},
                   "dsr-sim: --graph ring:2: expected ring:N with N in 3..100000, e.g. ring:8");
  ExpectUsageError({"--graph", "geometric:20:0.05:1"}, "--graph geometric:20:0.05:1: not connected");
}

TEST_F(DsrSim, AdaptiveBetaWritesItsScheduleAndReplaysItBitForBit) {
  const std::string schedule = dir_.File("schedule.csv");
  const std::string adaptive_csv = dir_.File("adaptive.csv");
  const std::string adaptive_json = dir_.File("adaptive.json");
  const ChildResult a = Run({"--graph", "grid:3x3", "--steps", "300", "--delay-steps", "2", "--beta", "adaptive",
                             "--write-beta-schedule", schedule, "--csv", adaptive_csv, "--metrics-json", adaptive_json});
  ASSERT_EQ(a.exit_status, 0) << a.err;
  EXPECT_TRUE(Contains(a.out, "beta adaptive (window 5, lead 5): 0 from step 0, ")) << a.out;
  EXPECT_EQ(ReadFile(schedule).rfind("from_step,beta,announced_step,window,", 0), 0u);
  EXPECT_TRUE(Contains(ReadFile(adaptive_json), "\"beta_mode\": \"adaptive\"")) << ReadFile(adaptive_json);
  const std::string replay_csv = dir_.File("replay.csv");
  const ChildResult r = Run({"--graph", "grid:3x3", "--steps", "300", "--delay-steps", "2", "--beta-schedule",
                             schedule, "--csv", replay_csv});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(ReadFile(replay_csv), ReadFile(adaptive_csv));
}

TEST_F(DsrSim, BadBetaScheduleAndBetaWords) {
  const std::string bad = dir_.Write("bad.csv", "from_step,beta\n0,0.3\n10,zero\n");
  ExpectUsageError({"--beta-schedule", bad}, bad + ":3: beta: expected a finite number, got 'zero'");
  ExpectUsageError({"--beta-schedule", dir_.File("none.csv")}, "none.csv: cannot open beta schedule file");
  const std::string unstable = dir_.Write("unstable.csv", "from_step,beta\n0,0.3\n50,0.95\n");
  ExpectUsageError({"--delay-steps", "1", "--beta-schedule", unstable},
                   unstable + ": beta 0.95 from step 50 (gamma 0.138161, delay 1): the recursion's spectral radius");
  ExpectUsageError({"--beta", "adaptiv"},
                   "the argument ('adaptiv') for option '--beta' is invalid: expected a number or adaptive");
  ExpectUsageError({"--beta", "adaptive", "--beta-schedule", bad}, "--beta-schedule: replays a schedule in place of");
  ExpectUsageError({"--beta", "adaptive", "--beta-window", "0"}, "--beta-window: expected 1..100000 steps, got 0");
}

}  // namespace
}  // namespace dsr::test
