// The plausible distortion: λ (normalised units, docs/conventions.md) outside [min, max] is
// rejected as a hypothesis, bounds the refinement and the votes. One range for every option
// set that needs it.
#pragma once

#include <cmath>

#include "geometry/two_view_model.h"

namespace radmatch {

struct LambdaRange {
  double min = -2.0, max = 1.0;

  bool valid() const { return std::isfinite(min) && std::isfinite(max) && min < max; }
  bool contains(double lambda) const { return std::isfinite(lambda) && lambda >= min && lambda <= max; }
  bool contains(const TwoViewModel& m) const { return contains(m.lambda1) && contains(m.lambda2); }
};

}  // namespace radmatch
