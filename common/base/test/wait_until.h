// For tests of threads and processes: poll a condition until it holds or a
// time limit passes.
#pragma once

#include <chrono>
#include <thread>

namespace shoal::testing {

// True as soon as cond() is; false if it is still false after `limit`.
template <class Cond>
bool WaitUntil(Cond cond, std::chrono::milliseconds limit = std::chrono::milliseconds(5000)) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!cond()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

}  // namespace shoal::testing
