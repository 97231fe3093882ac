// Telling a test's /dev/shm entries from those of runs beside it by their Fast DDS names
// (support/processes.hpp): pure functions of the names, no /dev/shm touched.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "dsr/support/processes.hpp"

namespace dsr::test {
namespace {

using support::ForeignSharedMemory;
using support::SharedMemoryHeld;
using support::SharedMemoryOwners;

// Domain 217 (ports 61650..61899); run "fxprobe"; processes 22769 (0x58f1) and 0x1234f1 (low 16
// bits 0x34f1). The names are those Fast DDS 2.9.1 made for a grid:2x2 run here.
const SharedMemoryOwners kOwners{{217}, {"other", "fxprobe"}, {22769, 0x1234f1}};

TEST(SharedMemoryOwners, APortOfTheTestsDomainIsItsOwnAndAPortOfAnotherIsForeign) {
  for (const char* own : {"fastrtps_port61665", "fastrtps_port61665_el", "fastrtps_port61650",
                          "sem.fastrtps_port61899_mutex"})
    EXPECT_FALSE(ForeignSharedMemory(own, kOwners)) << own;
  for (const char* other : {"fastrtps_port61649", "fastrtps_port61900_el", "sem.fastrtps_port7411_mutex"})
    EXPECT_TRUE(ForeignSharedMemory(other, kOwners)) << other;
}

TEST(SharedMemoryOwners, ADataSharingPoolNamesTheProcessThatMadeIt) {
  EXPECT_FALSE(ForeignSharedMemory("fast_datasharing_01.0f.78.fd.f1.58.1f.a9.02.00.00.00_0.0.3.3", kOwners));
  EXPECT_FALSE(ForeignSharedMemory("fast_datasharing_01.0f.78.fd.f1.34.00.00.01.00.00.00_0.0.4.3", kOwners));
  EXPECT_TRUE(ForeignSharedMemory("fast_datasharing_01.0f.78.fd.f0.58.08.f4.01.00.00.00_0.0.3.3", kOwners));
}

TEST(SharedMemoryOwners, TheSourcesPoolsAreNamedByTheRunId) {
  EXPECT_FALSE(ForeignSharedMemory("fast_datasharing_44.53.52.73.ca.5c.bd.c5.dc.87.a7.6f_0.0.3.3", kOwners));
  EXPECT_FALSE(ForeignSharedMemory("fast_datasharing_44.53.52.73.ca.5c.bd.c5.dc.87.a7.6f_0.0.6.4", kOwners));
  EXPECT_TRUE(ForeignSharedMemory("fast_datasharing_44.53.52.73.08.e0.b5.d7.11.86.a2.1c_0.0.6.4", kOwners));
}

TEST(SharedMemoryOwners, NamesThatTellNoOwnerAreNeverForeign) {
  for (const char* unknown : {"fastrtps_1fd898bf6c050de2", "fastrtps_1fd898bf6c050de2_el", "fastrtps_port",
                              "fastrtps_port12", "something-else", "fast_datasharing_01.0f.78"})
    EXPECT_FALSE(ForeignSharedMemory(unknown, kOwners)) << unknown;
}

TEST(SharedMemoryOwners, APortsSemaphoreIsHeldWithItsPort) {
  const std::vector<std::string> held{"fastrtps_port7411", "sem.other_mutex"};
  EXPECT_TRUE(SharedMemoryHeld("fastrtps_port7411", held));
  EXPECT_TRUE(SharedMemoryHeld("sem.fastrtps_port7411_mutex", held));
  EXPECT_TRUE(SharedMemoryHeld("sem.other_mutex", held));
  EXPECT_FALSE(SharedMemoryHeld("sem.fastrtps_port7413_mutex", held));
  EXPECT_FALSE(SharedMemoryHeld("fastrtps_port7413", held));
}

}  // namespace
}  // namespace dsr::test
