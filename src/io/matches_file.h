// Correspondence files: one correspondence a line, the first four numbers x1 y1 x2 y2 in
// pixels, further columns ignored (but for an optional score column), '#' starts a comment,
// blank lines skipped.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace radmatch {

struct MatchesFile {
  std::vector<Eigen::Vector2d> x1, x2;
  std::vector<int> line_numbers;  // 1-based line of each row, for messages
  std::vector<double> scores;     // of each row, when read with a score column; else empty
  int size() const { return static_cast<int>(x1.size()); }
};

// Throws InputError when the file cannot be opened or (naming the file and line) when
// a row is malformed: fewer than four numbers, a non-numeric field, NaN or infinity.
// score_column > 0: the 1-based column (5 or more) holding each row's quality score, which
// must be there and be a finite number (InputError naming the file, line and column);
// the columns between the fourth and it are ignored. 0: no scores.
MatchesFile read_matches_file(const std::string& path, int score_column = 0);

// Points outside the pixel area [−0.5, W − 0.5] × [−0.5, H − 0.5] of their image.
// strict: throws InputError naming the file and line of the first one.
// Otherwise points within border_px of the area are kept (tools with 1-based coordinates, or
// detectors that refine past the edge, put some there), and the rows with a point farther
// out are removed from m and counted in the result, whose first_* name the first of them.
struct BorderScreen {
  int kept_near_border = 0, dropped = 0;
  int first_line = 0, first_image = 0;  // of the first dropped row
  Eigen::Vector2d first_point = Eigen::Vector2d::Zero();
  std::vector<int> dropped_lines;
};
constexpr double kBorderTolerancePx = 2.0;
BorderScreen screen_matches_to_images(MatchesFile& m, const std::string& path, int w1, int h1, int w2, int h2,
                                      bool strict, double border_px = kBorderTolerancePx);

}  // namespace radmatch
