#include "process_test.hpp"

#include <signal.h>

#include <algorithm>
#include <iostream>
#include <sstream>

namespace dsr::test {

namespace fs = std::filesystem;
using std::chrono::seconds;

ProcessTest::ProcessTest(std::string tag, SharedMemoryCheck check) : tag_(std::move(tag)), check_(check) {}

void ProcessTest::SetUp() {
  leases_.emplace_back();
  run_id_ = leases_.front().RunId(tag_);
  run_ids_ = {run_id_};
  dir_ = fs::temp_directory_path() /
         ("dsr-" + run_id_ + "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(dir_);  // the name is unique to this lease: anything there is stale
  fs::create_directories(dir_);
  shm_before_ = support::SharedMemoryEntries();
  first_spawned_ = support::ProcessGroup::SpawnedPids().size();
}

void ProcessTest::TearDown() {
  group_.WaitAll(seconds(10));
  const std::vector<std::string> left = SharedMemoryLeft();
  if (check_ == SharedMemoryCheck::kNothingLeft) {
    std::string names;
    for (const std::string& entry : left) names += " " + entry;
    EXPECT_TRUE(left.empty()) << left.size() << " /dev/shm entries left behind:" << names;
  }
  for (const std::string& entry : left) {
    if (check_ == SharedMemoryCheck::kOnlyWhatKilledHeld) {
      EXPECT_TRUE(support::SharedMemoryHeld(entry, killed_held_))
          << "/dev/shm/" << entry << " left by a process that ended by itself";
    }
    fs::remove(fs::path("/dev/shm") / entry);  // throws, failing the test, if it cannot
  }
  if (!HasFailure()) fs::remove_all(dir_);
  else std::cerr << "logs kept in " << dir_.string() << "\n";
}

std::vector<std::string> ProcessTest::RunOptions() const {
  return {"--domain", std::to_string(domain()), "--run-id", run_id_};
}

std::vector<std::string> ProcessTest::WithRun(std::vector<std::string> options) const {
  const std::vector<std::string> run = RunOptions();
  options.insert(options.end(), run.begin(), run.end());
  return options;
}

const support::DomainLease& ProcessTest::LeaseAnotherDomain() {
  leases_.emplace_back();
  return leases_.back();
}

void ProcessTest::StartNetwork(support::ProcessGroup& group, int agents, const std::vector<std::string>& options,
                               const NetworkStart& start) {
  std::vector<std::string> common = options;
  const std::vector<std::string> run = start.run_options.empty() ? RunOptions() : start.run_options;
  common.insert(common.end(), run.begin(), run.end());
  const auto run_id = std::find(run.begin(), run.end(), "--run-id");  // what its source's pools are named by
  if (run_id != run.end() && run_id + 1 != run.end()) run_ids_.push_back(*(run_id + 1));
  support::SpawnNetwork(group, {DSR_AGENT, DSR_SOURCE, DSR_MONITOR}, agents, common,
                        start.dir.empty() ? dir_.string() : start.dir, start.readout, start.monitor_options);
}

support::Child& ProcessTest::ChildNamed(const std::string& name) {
  for (support::Child& c : group_.children())
    if (c.name == name) return c;
  throw std::out_of_range("no child " + name);
}

Time ProcessTest::Kill(const std::string& name) {
  const pid_t pid = ChildNamed(name).pid;
  const std::vector<std::string> held = support::SharedMemoryHeldBy(pid);
  kill(pid, SIGKILL);
  const Time killed_at = std::chrono::steady_clock::now();
  killed_held_.insert(killed_held_.end(), held.begin(), held.end());
  std::sort(killed_held_.begin(), killed_held_.end());
  return killed_at;
}

Time ProcessTest::KillMidRun(const std::string& name) {
  EXPECT_TRUE(support::WaitForText(Path("agent-1.log"), ": GO ", seconds(60))) << support::ReadFile(Path("agent-1.log"));
  EXPECT_TRUE(support::WaitForText(Path("monitor.log"), "within 2%", seconds(30))) << support::ReadFile(Path("monitor.log"));
  return Kill(name);
}

std::string ProcessTest::AllLogs() const {
  std::string all;
  for (const support::Child& c : group_.children())
    all += "--- " + c.name + "\n" + support::ReadFile(c.log);
  return all;
}

std::vector<std::string> ProcessTest::SharedMemoryLeft() const {
  support::SharedMemoryOwners owners;
  for (const support::DomainLease& lease : leases_) owners.domains.push_back(lease.domain());
  owners.run_ids = run_ids_;
  const std::vector<pid_t> spawned = support::ProcessGroup::SpawnedPids();
  owners.pids.assign(spawned.begin() + static_cast<std::ptrdiff_t>(first_spawned_), spawned.end());
  return support::SharedMemoryLeftBy(owners, shm_before_);
}

std::string ProcessTest::ReferenceCsv(const std::vector<std::string>& scenario, const std::string& file) {
  std::vector<std::string> sim{DSR_SIM, "--csv", Path(file)};
  sim.insert(sim.end(), scenario.begin(), scenario.end());
  support::ProcessGroup reference;
  const std::string log = Path(fs::path(file).stem().string() + ".log");
  reference.Spawn("dsr-sim", sim, log);
  const bool in_time = reference.WaitAll(seconds(60));
  const int status = reference.at("dsr-sim").status;
  if (!in_time || status != 0) {
    ADD_FAILURE() << "dsr-sim " << (in_time ? "exited with " + std::to_string(status) : std::string("timed out"))
                  << ":\n" << support::ReadFile(log);
    return "";
  }
  return support::ReadFile(Path(file));
}

::testing::AssertionResult SameBytes(const std::string& actual, const std::string& expected) {
  if (actual == expected) return ::testing::AssertionSuccess();
  const size_t at = static_cast<size_t>(
      std::mismatch(actual.begin(), actual.end(), expected.begin(), expected.end()).first - actual.begin());
  const size_t line_start = at == 0 ? 0 : actual.rfind('\n', at - 1) + 1;  // npos + 1 == 0
  const long line = std::count(actual.begin(), actual.begin() + static_cast<std::ptrdiff_t>(at), '\n') + 1;
  auto line_of = [&](const std::string& text) {
    if (line_start >= text.size()) return std::string("(end of file)");
    return text.substr(line_start, std::min<size_t>(text.find('\n', line_start) - line_start, 200));
  };
  return ::testing::AssertionFailure() << actual.size() << " bytes against " << expected.size()
                                       << ", first different at line " << line << ":\n  got      " << line_of(actual)
                                       << "\n  expected " << line_of(expected);
}

std::string RowsFrom(const std::string& csv, long from) {
  std::istringstream in(csv);
  std::string line, rows;
  for (long row = -1; std::getline(in, line); ++row)
    if (row < 0 || row >= from) rows += line + "\n";
  return rows;
}

}  // namespace dsr::test
