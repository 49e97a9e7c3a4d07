// ScopedTempDir: a fresh, empty directory for one test, removed with its contents when the
// object goes out of scope. Names are unique per process and per object, so tests may run in
// parallel (ctest -j) without sharing files.
#pragma once

#include <filesystem>
#include <string>

namespace gestalt::testing {

class ScopedTempDir {
 public:
  ScopedTempDir();
  ~ScopedTempDir();
  ScopedTempDir(const ScopedTempDir&) = delete;
  ScopedTempDir& operator=(const ScopedTempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // path() / name.
  std::filesystem::path File(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// Writes `bytes` to `path` (binary); aborts the test binary with a message on failure.
void WriteBytes(const std::filesystem::path& path, const std::string& bytes);

}  // namespace gestalt::testing
