#include "tests/support/run_program.h"

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace gestalt::testing {

std::string Quote(const std::string& arg) {
  std::string q = "'";
  for (const char c : arg) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

ProgramResult RunProgram(const std::string& program, const std::vector<std::string>& args,
                         const ScopedTempDir& dir) {
  std::string cmd = Quote(program);
  for (const std::string& a : args) cmd.append(" ").append(Quote(a));
  const std::filesystem::path out = dir.File("stdout.txt"), err = dir.File("stderr.txt");
  // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string.
  cmd.append(" >").append(Quote(out.string()));
  cmd.append(" 2>").append(Quote(err.string()));
  cmd.append(" </dev/null");
  const int status = std::system(cmd.c_str());
  ProgramResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = ReadText(out);
  r.err = ReadText(err);
  return r;
}

}  // namespace gestalt::testing
