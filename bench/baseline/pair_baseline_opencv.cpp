// The OpenCV baseline of bench_pair_real (opencv_baseline.h) as its own program linked to
// OpenCV alone, so that its start-up is OpenCV's, not radmatch's.
//   usage: bench_pair_baseline_opencv A B F|H [OUT.txt]   (OUT: the 3×3 matrix in pixels)
#include <cstdio>
#include <string>

#include "opencv_baseline.h"

int main(int argc, char** argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: bench_pair_baseline_opencv A B F|H [OUT.txt]\n");
    return 2;
  }
  const radmatch::bench::Baseline b = radmatch::bench::opencv_baseline(argv[1], argv[2], std::string(argv[3]) == "F");
  std::printf("%d matches, %d inliers\n", b.matches, b.inliers);
  if (b.model.empty()) return 1;
  if (argc > 4) {
    FILE* f = std::fopen(argv[4], "w");
    if (!f) return 3;
    for (int r = 0; r < 3; ++r) std::fprintf(f, "%.17g %.17g %.17g\n", b.model.at<double>(r, 0), b.model.at<double>(r, 1), b.model.at<double>(r, 2));
    std::fclose(f);
  }
  return 0;
}
