#include "tests/support/shared_data.h"

#include <cstdlib>
#include <system_error>

namespace gestalt::testing {
namespace {

std::optional<std::filesystem::path> ExistingFromEnv(const char* variable,
                                                     std::string_view relative) {
  const char* root = std::getenv(variable);
  if (root == nullptr || *root == '\0') return std::nullopt;
  std::filesystem::path path(root);
  if (!relative.empty()) path /= relative;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec) || ec) return std::nullopt;
  return path;
}

}  // namespace

std::optional<std::filesystem::path> SharedPath(std::string_view relative) {
  return ExistingFromEnv("GESTALT_SHARED_DIR", relative);
}

std::optional<std::filesystem::path> SourceDir() {
  return ExistingFromEnv("GESTALT_SOURCE_DIR", {});
}

}  // namespace gestalt::testing
