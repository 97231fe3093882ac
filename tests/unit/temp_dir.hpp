#pragma once
// A private directory under /tmp for the files a test writes, removed with everything in it.
#include <string>

namespace dsr::test {

class TempDir {
 public:
  TempDir();  ///< mkdtemp("/tmp/dsr-unit-XXXXXX"); throws std::runtime_error on failure
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  /// The path of `name` inside the directory (the file need not exist).
  std::string File(const std::string& name) const;
  /// Writes `text` to `name` inside the directory and returns its path.
  std::string Write(const std::string& name, const std::string& text) const;

 private:
  std::string path_;
};

/// The whole content of a file, bytes as they are; throws std::runtime_error if unreadable.
std::string ReadFile(const std::string& path);

}  // namespace dsr::test
