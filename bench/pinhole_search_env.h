// The benchmarks' override of EstimateOptions::pinhole_search, for comparing the two searches
// of the pinhole model in one build: RADMATCH_BENCH_PINHOLE_F and RADMATCH_BENCH_PINHOLE_H in
// the environment, each usac_magsac or radmatch, for both uses of that family (unset: the library's defaults).
#pragma once

#include <cstdlib>

#include "pipeline/estimate_pipeline.h"

namespace radmatch::bench {

inline void apply_pinhole_search_env(EstimateOptions& o) {
  if (const char* f = std::getenv("RADMATCH_BENCH_PINHOLE_F")) o.pinhole_search.set(ModelKind::F, parse_pinhole_search(f));
  if (const char* h = std::getenv("RADMATCH_BENCH_PINHOLE_H")) o.pinhole_search.set(ModelKind::H, parse_pinhole_search(h));
}

}  // namespace radmatch::bench
