// The images of a ranking and their features, each image loaded and described once, on first
// use, by whichever pair (or the shortlist) needs it first, then shared: `radmatch rank` keeps
// every image's features in memory for the run. Thread-safe.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "pipeline/pair_pipeline.h"

namespace radmatch {

class FeatureStore {
 public:
  // `disk_cache_dir` non-empty: features are also read from and written to that disk cache
  // (created if missing; throws IoError if it cannot be).
  FeatureStore(const std::vector<std::string>& images, const PairOptions& options, const std::string& disk_cache_dir);
  FeatureStore(const FeatureStore&) = delete;
  FeatureStore& operator=(const FeatureStore&) = delete;

  // The features of the image at `path` (one of the images given, or added on first use);
  // throws InputError when it cannot be read.
  const ImageFeatures& get(const std::string& path);
  const FeatureDiskCache* disk_cache() const { return disk_cache_.get(); }

  // Summed over the images loaded so far.
  double decode_ms() const;   // loading (and the failed attempts)
  double feature_ms() const;  // detecting or reading features
  int disk_hits() const;
  int size() const;  // images known (given or added)

 private:
  struct Slot {
    std::once_flag once;
    std::unique_ptr<ImageFeatures> features;
    std::string error;
    double load_ms = 0.0;
  };
  Slot& slot(const std::string& path);

  PairOptions options_;
  std::unique_ptr<FeatureDiskCache> disk_cache_;
  mutable std::mutex mutex_;  // guards slots_ (the map; each slot is guarded by its once_flag)
  std::map<std::string, std::unique_ptr<Slot>> slots_;
};

}  // namespace radmatch
