// An on-disk cache of per-image features (`radmatch rank --cache DIR`), so that a folder that
// is ranked again, or a second ranking over some of the same images, skips detection. One
// file per image and feature kind, named by a hash of what determines the features: the
// image's content (a hash of its decoded pixels and its size: a file replaced by another with
// the same name, size and time is a miss), the detector's options and the format version.
// Each file repeats that key and ends with a checksum of the whole, and every field is
// validated on reading (counts, finite coordinates inside the image, 128 finite floats a SIFT
// descriptor), so a collision, a stale, damaged or foreign file is a miss, never wrong
// features, and is rewritten.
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

  // `grey`: the image the features are of (8-bit, one channel).
  std::optional<std::vector<Keypoint>> load_harris(const cv::Mat& grey, const HarrisOptions& o) const;
  // The stores return false when the file could not be written (never throw).
  bool store_harris(const cv::Mat& grey, const HarrisOptions& o, const std::vector<Keypoint>& kps) const;
  std::optional<SiftFeatures> load_sift(const cv::Mat& grey, const SiftOptions& o) const;
  bool store_sift(const cv::Mat& grey, const SiftOptions& o, const SiftFeatures& f) const;

  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
};

}  // namespace radmatch
