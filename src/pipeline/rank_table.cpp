#include "pipeline/rank_table.h"

#include <cmath>
#include <cstdio>

namespace radmatch {
namespace {

std::string fmt(double v, const char* f) {
  if (!std::isfinite(v)) return "nan";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

std::string ranking_tsv(const std::vector<RankRow>& rows, bool header) {
  std::string text;
  if (header) text += "score\tf_inliers\th_inliers\tlambda1\tlambda2\timage1\timage2\n";
  for (const RankRow& r : rows)
    text += fmt(r.score, "%.4f") + "\t" + std::to_string(r.f_inliers) + "\t" + std::to_string(r.h_inliers) + "\t" +
            fmt(r.lambda1, "%.5f") + "\t" + fmt(r.lambda2, "%.5f") + "\t" + r.image1 + "\t" + r.image2 + "\n";
  return text;
}

}  // namespace radmatch
