#pragma once
// Graph files the parser must reject, shared by the parser tests and the dsr-sim tests.
#include <gtest/gtest.h>

#include <ostream>
#include <string>
#include <vector>

namespace dsr::test {

struct BadGraphCase {
  std::string name;     ///< a test-name-safe label
  std::string text;     ///< the file content
  int line;             ///< the line the message names; 0 for a whole-file error
  std::string message;  ///< the text after "FILE:LINE: "
};

const std::vector<BadGraphCase>& BadGraphCases();

/// Prints the name (gtest and ctest show it instead of the object's bytes).
void PrintTo(const BadGraphCase& c, std::ostream* out);
/// The case's name, for INSTANTIATE_TEST_SUITE_P.
std::string BadGraphCaseName(const ::testing::TestParamInfo<BadGraphCase>& param);

/// "FILE:LINE: message" (or "FILE: message" for a whole-file error) as core/src/graph.cpp words it.
std::string ExpectedMessage(const BadGraphCase& c, const std::string& file);

}  // namespace dsr::test
