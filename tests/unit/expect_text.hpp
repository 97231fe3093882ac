#pragma once
// Small assertions on messages, shared by both test executables.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace dsr::test {

/// `text` contains `fragment`.
inline ::testing::AssertionResult Contains(const std::string& text, const std::string& fragment) {
  if (text.find(fragment) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "\"" << text << "\"\n  does not contain\n\""
                                       << fragment << "\"";
}

/// The message of the std::invalid_argument `action` throws; a test failure (and "") if it
/// throws nothing or something else.
template <typename Action>
std::string InvalidArgumentMessage(Action&& action) {
  try {
    action();
  } catch (const std::invalid_argument& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected std::invalid_argument, got: " << e.what();
    return {};
  }
  ADD_FAILURE() << "expected std::invalid_argument, nothing was thrown";
  return {};
}

}  // namespace dsr::test
