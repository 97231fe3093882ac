#pragma once
// What --version prints after a DDS program's name: the project's version and the Fast DDS it
// runs on, "1.0.0 (Fast DDS 2.9.1)". Header only, so that dsr-bench, which starts the DDS
// programs without linking Fast DDS itself, says the same.
#include <fastrtps/config.h>

#include <string>

#include "dsr/core/version.hpp"

namespace dsr::dds {

/// Fast DDS 2.9 has no run-time version call: this is the version compiled against. Its library's
/// soname carries the major and minor version (libfastrtps.so.2.9), so the program runs on that
/// one, and Debian's package pins it to the patch level it was built with.
inline std::string VersionWithFastDds() {
  return std::string(kVersion) + " (Fast DDS " FASTRTPS_VERSION_STR ")";
}

}  // namespace dsr::dds
