// Correspondence files: one correspondence a line, the first four numbers x1 y1 x2 y2 in
// pixels, further columns ignored, '#' starts a comment, blank lines skipped.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace radmatch {

struct MatchesFile {
  std::vector<Eigen::Vector2d> x1, x2;
  std::vector<int> line_numbers;  // 1-based line of each row, for messages
  int size() const { return static_cast<int>(x1.size()); }
};

// Throws InputError when the file cannot be opened or (naming the file and line) when
// a row is malformed: fewer than four numbers, a non-numeric field, NaN or infinity.
MatchesFile read_matches_file(const std::string& path);

// Throws InputError naming the file and line of the first point outside [−0.5, W − 0.5] ×
// [−0.5, H − 0.5] (the pixel area) of its image.
void check_matches_inside(const MatchesFile& m, const std::string& path, int w1, int h1, int w2, int h2);

}  // namespace radmatch
