// An on-disk cache of per-image features (`radmatch rank --cache DIR`), so that a folder that
// is ranked again, or a second ranking over some of the same images, skips detection. One
// file per image and feature kind, named by a hash of what determines the features: the
// image's canonical path, size and modification time, the detector's options and the format
// version. Each file repeats that key, so a hash collision or a stale file is a miss, never
// wrong features; a damaged file is a miss too (and is rewritten).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "features/keypoints.h"
#include "features/sift_matcher.h"

namespace radmatch {

class FeatureDiskCache {
 public:
  // Creates `dir` if missing; throws IoError if it cannot.
  explicit FeatureDiskCache(std::string dir);

  std::optional<std::vector<Keypoint>> load_harris(const std::string& image_path, const HarrisOptions& o) const;
  void store_harris(const std::string& image_path, const HarrisOptions& o, const std::vector<Keypoint>& kps) const;
  std::optional<SiftFeatures> load_sift(const std::string& image_path, const SiftOptions& o) const;
  void store_sift(const std::string& image_path, const SiftOptions& o, const SiftFeatures& f) const;

  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
};

}  // namespace radmatch
