#pragma once
// What every harness asserts: a rejected input gives one line naming the file (and the line),
// an accepted one keeps its invariants. A broken assertion aborts, which libFuzzer reports.
#include <algorithm>
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace dsr::fuzz {

/// Aborts with `why` (and `detail`, e.g. the message) unless `ok`.
inline void Require(bool ok, const char* why, const std::string& detail = {}) {
  if (ok) return;
  std::fprintf(stderr, "dsr fuzz: invariant broken: %s\n  %s\n", why, detail.c_str());
  std::abort();
}

/// The fuzzer's bytes as text.
inline std::string Text(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// How many lines std::getline reads from `text`.
inline int LineCount(const std::string& text) {
  const auto newlines = static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  return newlines + (!text.empty() && text.back() != '\n' ? 1 : 0);
}

/// `message` is one line, "FILE:LINE: what" with LINE a line of `text`, or "FILE: what" for an
/// error of the whole file (a graph without a path from the source, say).
inline void RequireFileMessage(const std::string& message, const std::string& file,
                               const std::string& text) {
  Require(message.find_first_of("\n\r") == std::string::npos, "message spans lines", message);
  Require(message.compare(0, file.size() + 1, file + ":") == 0, "message does not name the file",
          message);
  size_t at = file.size() + 1;
  if (at < message.size() && std::isdigit(static_cast<unsigned char>(message[at]))) {
    const size_t colon = message.find(':', at);
    Require(colon != std::string::npos, "no ':' after the line number", message);
    const long line = std::strtol(message.c_str() + at, nullptr, 10);
    // An empty file may name line 1, where the first line was expected.
    Require(line >= 1 && line <= std::max(LineCount(text), 1), "line number outside the file",
            message);
    at = colon + 1;
  }
  Require(message.compare(at, 1, " ") == 0 && message.size() > at + 1,
          "expected 'FILE:LINE: what' or 'FILE: what'", message);
}

}  // namespace dsr::fuzz
