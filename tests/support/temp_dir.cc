#include "tests/support/temp_dir.h"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <system_error>

namespace gestalt::testing {

ScopedTempDir::ScopedTempDir() {
  static std::atomic<int> counter{0};
  const std::filesystem::path base = std::filesystem::temp_directory_path();
  for (;;) {
    const std::string name =
        "gestalt_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter.fetch_add(1));
    path_ = base / name;
    std::error_code ec;
    if (std::filesystem::create_directory(path_, ec)) return;
    if (ec) {
      std::fprintf(stderr, "cannot create %s: %s\n", path_.c_str(), ec.message().c_str());
      std::abort();
    }
    // The name exists (left over from an earlier process with the same pid): try the next.
  }
}

ScopedTempDir::~ScopedTempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

void WriteBytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::fprintf(stderr, "cannot write %s\n", path.c_str());
    std::abort();
  }
}

}  // namespace gestalt::testing
