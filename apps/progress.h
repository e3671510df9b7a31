// A one-line progress bar on stderr (count, rate, time left), drawn only when stderr is a
// terminal; lines printed through it (errors) clear the bar first so they stay readable.
#pragma once

#include <chrono>
#include <mutex>
#include <string>

namespace radmatch::cli {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  ~ProgressBar();

  bool enabled() const { return enabled_; }
  // Redraws at most ten times a second (always when finished == total).
  void update(int finished, int total);
  // Prints one line on stderr, above the bar. Thread-safe.
  void print_line(const std::string& line);
  // Removes the bar.
  void finish();

 private:
  void draw_locked();
  void clear_locked();

  std::string label_;
  bool enabled_ = false;
  bool drawn_ = false;
  int finished_ = 0, total_ = 0;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::mutex mutex_;
};

}  // namespace radmatch::cli
