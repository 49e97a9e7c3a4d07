// Locating the shared research folder (data/, eval/) that tests read when it is present.
//
// gestalt_add_test() sets GESTALT_SHARED_DIR for every test. The data sets are never part of
// the repository, so a missing folder or file is normal: callers GTEST_SKIP() on nullopt.
#pragma once

#include <filesystem>
#include <optional>
#include <string_view>

namespace gestalt::testing {

// GESTALT_SHARED_DIR / `relative` when that file or folder exists, otherwise nullopt (also when
// the variable is unset or empty).
std::optional<std::filesystem::path> SharedPath(std::string_view relative);

// GESTALT_SOURCE_DIR (the repository root) when set and present, otherwise nullopt.
std::optional<std::filesystem::path> SourceDir();

}  // namespace gestalt::testing
