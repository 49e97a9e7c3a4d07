// GESTALT_CHECK: a broken contract aborts with the failed condition and its location.
// Used for programming errors only; recoverable failures return a Status (engine/status.h).
#pragma once

#include <cstdio>
#include <cstdlib>

#define GESTALT_CHECK(cond)                                                                 \
  do {                                                                                      \
    if (!(cond)) {                                                                          \
      std::fprintf(stderr, "%s:%d: GESTALT_CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                         \
    }                                                                                       \
  } while (false)
