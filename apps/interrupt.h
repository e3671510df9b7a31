// Ctrl-C (SIGINT) and SIGTERM during a batch: the first raises a stop flag (no new images are
// started, the ones in progress finish or drop their temporary files); the second removes the
// registered temporary files and exits at once. Both paths leave no partial output.
#pragma once

#include <atomic>

#include "imaging/output_file.h"

namespace radmatch::cli {

inline constexpr int kInterruptedExit = 130;  // 128 + SIGINT, as shells report it

class InterruptGuard {
 public:
  explicit InterruptGuard(imaging::TempFileRegistry* temps);  // installs the handlers
  ~InterruptGuard();                                          // restores the previous ones
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  static const std::atomic<bool>& stop_flag();
};

}  // namespace radmatch::cli
