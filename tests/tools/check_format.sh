#!/bin/sh
# Format check (CTest tools/clang_format): clang-format --dry-run --Werror over every *.h / *.cc
# in the library, tool, test and benchmark folders. Run from the repository root.
# $1: the clang-format found at configure time (may be empty or *-NOTFOUND); else PATH is tried.
# Exit 77 (CTest SKIP_RETURN_CODE) when no clang-format is available.
set -u
tool="${1:-}"
case "$tool" in
  "" | *NOTFOUND) tool="$(command -v clang-format || true)" ;;
esac
if [ -z "$tool" ] || [ ! -x "$tool" ]; then
  echo "clang-format not found: format check skipped"
  exit 77
fi
files="$(find engine kernels pipeline tools tests bench -type f \( -name '*.h' -o -name '*.cc' \) 2>/dev/null | sort)"
if [ -z "$files" ]; then
  echo "no C++ files found (run from the repository root)"
  exit 1
fi
# shellcheck disable=SC2086
"$tool" --dry-run --Werror $files
status=$?
if [ $status -ne 0 ]; then
  echo "clang-format: files above are not formatted; fix with: $tool -i <file>"
fi
exit $status
