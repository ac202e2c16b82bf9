#pragma once
// What every fuzz target holds the code to (docs/fuzzing.md). The tool's contract (README, exit
// codes): bad input is a std::invalid_argument (exit 2), as is an input that asks for more memory
// than there is (std::bad_alloc, exit 2); anything else that escapes is an internal error (exit 70),
// a bug. A target catches exactly those rejections and lets everything else escape, so that
// libFuzzer reports it as a crash; a broken promise that throws nothing is reported by
// FuzzCheck() as an abort naming it.

#include <cstdio>
#include <cstdlib>

namespace sdre::fuzz {

/// Aborts (a crash for libFuzzer, a failed replay for ctest) with `what` on stderr unless `ok`.
inline void FuzzCheck(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "sdre fuzz: broken promise: %s\n", what);
  std::abort();
}

}  // namespace sdre::fuzz
