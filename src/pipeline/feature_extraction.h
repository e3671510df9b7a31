// Features as their own step (`radmatch features`): the Harris corners and SIFT features that
// `pair` and `rank` use, computed for many images in parallel and stored in a feature disk
// cache (features/feature_cache.h), so that a later `rank --cache DIR` (or any run with the
// same cache and front-end options) does no detection. The options are the pair pipeline's:
// the same HarrisOptions and SiftOptions give the same cache keys.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "pipeline/pair_pipeline.h"

namespace radmatch {

struct FeatureExtractionOptions {
  PairOptions pair;            // its harris and sift options are the ones stored
  bool harris = true, sift = true;
  std::string cache_dir;       // required; created if missing
  int jobs = 1;                // images worked on at once, one thread each
  std::function<void(const std::string& line)> on_error;  // one line per failed image
  std::function<void(int finished, int total)> on_progress;
};

struct FeatureExtractionResult {
  int images = 0;
  int computed = 0;   // feature sets detected and stored
  int cached = 0;     // feature sets already in the cache
  int failed = 0;     // images that could not be read
  int unwritten = 0;  // feature sets detected but not stored (the cache could not be written)
  double seconds = 0.0;
};

// Throws IoError when the cache folder cannot be created.
FeatureExtractionResult extract_features(const std::vector<std::string>& images, const FeatureExtractionOptions& options);

}  // namespace radmatch
