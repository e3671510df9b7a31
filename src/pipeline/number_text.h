// A number as text with a fixed number of decimals, for the reasons and summaries the
// pipeline words (e.g. "-0.286 +- 0.021").
#pragma once

#include <cstdio>
#include <string>

namespace radmatch {

inline std::string fixed_text(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

}  // namespace radmatch
