// The domain allocator of the multi-process tests and the benchmark (support/domain_lease.hpp),
// each test in a private lock directory so that runs beside it cannot change which domain is free.
#include "dsr/support/domain_lease.hpp"

#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "expect_text.hpp"
#include "temp_dir.hpp"

namespace dsr::test {
namespace {

using support::DomainLease;

// Whether another open file of `domain`'s lock could take it now (as another process would).
bool Free(const TempDir& dir, int domain) {
  const int fd = open(dir.File(std::to_string(domain) + ".lock").c_str(), O_RDONLY);
  if (fd < 0) return true;  // never leased
  const bool free = flock(fd, LOCK_EX | LOCK_NB) == 0;
  close(fd);
  return free;
}

TEST(DomainLease, TwoLeasesInOneProcessGetTheLowestTwoDomains) {
  const TempDir dir;
  const DomainLease first(dir.path()), second(dir.path());
  EXPECT_EQ(first.domain(), DomainLease::kFirstDomain);
  EXPECT_EQ(second.domain(), DomainLease::kFirstDomain + 1);
  EXPECT_FALSE(Free(dir, first.domain()));
  EXPECT_FALSE(Free(dir, second.domain()));
}

TEST(DomainLease, AReleasedDomainIsTakenAgainByTheNextLease) {
  const TempDir dir;
  DomainLease first(dir.path());
  const DomainLease second(dir.path());
  const int domain = first.domain();
  first.Release();
  EXPECT_EQ(first.domain(), 0);
  EXPECT_TRUE(Free(dir, domain));
  const DomainLease third(dir.path());
  EXPECT_EQ(third.domain(), domain);
  EXPECT_FALSE(Free(dir, domain));
}

TEST(DomainLease, TheDestructorReleasesTheDomain) {
  const TempDir dir;
  int domain = 0;
  {
    const DomainLease lease(dir.path());
    domain = lease.domain();
    EXPECT_FALSE(Free(dir, domain));
  }
  EXPECT_TRUE(Free(dir, domain));
}

TEST(DomainLease, ADomainLockedElsewhereIsSkipped) {
  const TempDir dir;
  dir.Write("1.lock", "");
  const int fd = open(dir.File("1.lock").c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(flock(fd, LOCK_EX | LOCK_NB), 0);
  const DomainLease lease(dir.path());
  EXPECT_EQ(lease.domain(), 2);
  close(fd);
}

TEST(DomainLease, RunIdsAreUniqueAndNameTheProcessAndTheDomain) {
  const TempDir dir;
  const DomainLease first(dir.path()), second(dir.path());
  EXPECT_NE(first.run_id(), second.run_id());
  const std::string pid = std::to_string(getpid());
  EXPECT_EQ(first.run_id().rfind(pid + "-", 0), 0u) << first.run_id();
  const std::string tail = "-" + std::to_string(second.domain());
  ASSERT_GT(second.run_id().size(), tail.size());
  EXPECT_EQ(second.run_id().substr(second.run_id().size() - tail.size()), tail) << second.run_id();
  EXPECT_EQ(second.RunId("wire"), "wire-" + second.run_id());
  EXPECT_EQ(first.run_id().find_first_not_of("0123456789-"), std::string::npos) << first.run_id();
}

TEST(DomainLease, AMovedLeaseKeepsItsDomainAndTheMovedFromOneHoldsNothing) {
  const TempDir dir;
  DomainLease first(dir.path());
  const int domain = first.domain();
  DomainLease moved(std::move(first));
  EXPECT_EQ(moved.domain(), domain);
  first.Release();  // NOLINT(bugprone-use-after-move): a moved-from lease releases nothing
  EXPECT_FALSE(Free(dir, domain));
  DomainLease other(dir.path());
  other = std::move(moved);  // the domain `other` held is freed, `domain` moves in
  EXPECT_EQ(other.domain(), domain);
  EXPECT_TRUE(Free(dir, domain + 1));
  EXPECT_FALSE(Free(dir, domain));
}

TEST(DomainLease, WhenEveryDomainIsTakenTheErrorNamesTheDirectory) {
  const TempDir dir;
  std::vector<DomainLease> all;
  for (int d = DomainLease::kFirstDomain; d <= DomainLease::kLastDomain; ++d) all.emplace_back(dir.path());
  std::set<int> domains;
  for (const DomainLease& lease : all) domains.insert(lease.domain());
  EXPECT_EQ(domains.size(), static_cast<size_t>(DomainLease::kLastDomain - DomainLease::kFirstDomain + 1));
  try {
    const DomainLease none(dir.path());
    ADD_FAILURE() << "a lease beyond the last domain: " << none.domain();
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(Contains(e.what(), "every DDS domain 1..232 is taken (lock files in " + dir.path() + ")"));
  }
}

TEST(DomainLease, AnUnusableDirectoryIsNamed) {
  const TempDir dir;
  const std::string file = dir.Write("not-a-directory", "");
  try {
    const DomainLease lease(file + "/domains");
    ADD_FAILURE() << "a lease in " << file << "/domains: " << lease.domain();
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(Contains(e.what(), "domain lease: cannot use the directory " + file + "/domains: "));
  }
}

TEST(DomainLease, AMissingDirectoryIsMadeWritableByEveryone) {
  const TempDir dir;
  const std::string shared = dir.File("domains");
  const DomainLease lease(shared);
  EXPECT_EQ(lease.domain(), DomainLease::kFirstDomain);
  struct stat info {};
  ASSERT_EQ(stat(shared.c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 07777, 01777u);
}

}  // namespace
}  // namespace dsr::test
