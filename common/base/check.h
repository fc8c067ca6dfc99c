// Two kinds of failure (the Drake THROW_UNLESS / DEMAND split):
//  - SHOAL_THROW_UNLESS: bad caller input; throws std::invalid_argument.
//  - SHOAL_DEMAND: a broken internal invariant; prints and aborts.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#define SHOAL_THROW_UNLESS(cond, msg)                                  \
  do {                                                                 \
    if (!(cond)) throw std::invalid_argument(std::string(msg));        \
  } while (0)

#define SHOAL_DEMAND(cond)                                                      \
  do {                                                                          \
    if (!(cond)) {                                                              \
      std::fprintf(stderr, "%s:%d: invariant failed: %s\n", __FILE__, __LINE__, \
                   #cond);                                                      \
      std::abort();                                                             \
    }                                                                           \
  } while (0)
