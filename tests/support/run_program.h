// Running a program as a user would, for the end-to-end tests of our executables: through the
// shell, with stdout and stderr captured in files of a temporary folder.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "tests/support/temp_dir.h"

namespace gestalt::testing {

// `arg` in single quotes for the shell.
std::string Quote(const std::string& arg);

// The whole file (empty when it cannot be read).
std::string ReadText(const std::filesystem::path& path);

struct ProgramResult {
  int exit_code = -1;  // 128 + signal when killed
  std::string out;
  std::string err;
};

// Runs `program args...` through the shell with stdin from /dev/null, capturing stdout and
// stderr in `dir` (stdout.txt, stderr.txt).
ProgramResult RunProgram(const std::string& program, const std::vector<std::string>& args,
                         const ScopedTempDir& dir);

}  // namespace gestalt::testing
