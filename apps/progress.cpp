#include "progress.h"

#include <unistd.h>

#include <cstdio>

namespace radmatch::cli {

ProgressBar::ProgressBar(std::string label)
    : label_(std::move(label)), enabled_(::isatty(STDERR_FILENO) == 1), start_(std::chrono::steady_clock::now()) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(int finished, int total) {
  std::lock_guard lock(mutex_);
  const bool changed = finished != finished_ || total != total_;
  finished_ = finished;
  total_ = total;
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const bool complete_now = finished == total && changed;
  if (drawn_ && !complete_now && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  draw_locked();
}

void ProgressBar::print_line(const std::string& line) {
  std::lock_guard lock(mutex_);
  clear_locked();
  std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
  if (enabled_ && total_ > 0) draw_locked();
}

void ProgressBar::finish() {
  std::lock_guard lock(mutex_);
  clear_locked();
}

void ProgressBar::clear_locked() {
  if (!drawn_) return;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
  drawn_ = false;
}

void ProgressBar::draw_locked() {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? finished_ / elapsed : 0.0;
  constexpr int kWidth = 30;
  const int filled = total_ > 0 ? kWidth * finished_ / total_ : 0;
  std::string bar(filled, '#');
  bar.append(kWidth - filled, '.');
  char left[32] = "--:--";
  if (rate > 0) {
    const long s = static_cast<long>((total_ - finished_) / rate + 0.5);
    std::snprintf(left, sizeof left, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  }
  std::fprintf(stderr, "\r%s [%s] %d/%d  %.1f images/s  %s left\033[K", label_.c_str(), bar.c_str(), finished_, total_,
               rate, left);
  std::fflush(stderr);
  drawn_ = true;
}

}  // namespace radmatch::cli
