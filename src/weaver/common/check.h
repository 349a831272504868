#pragma once
/// Always-on invariant check (also in Release). For programming errors, not user input.

#include <cstdio>
#include <cstdlib>

#define WEAVER_CHECK(cond)                                                          \
  do {                                                                              \
    if (!(cond)) {                                                                  \
      std::fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                 \
    }                                                                               \
  } while (false)
