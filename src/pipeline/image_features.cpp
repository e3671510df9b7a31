// The per-image features of a pair (ImageFeatures, pair_pipeline.h): Harris corners, their
// correlation patches, the coarse level, SIFT; each computed once, from the disk cache when it
// has them.
#include <mutex>

#include "pipeline/pair_stages.h"

namespace radmatch {

ImageFeatures::ImageFeatures(LoadedImage image, const PairOptions& o, const FeatureDiskCache* disk_cache)
    : image_(std::move(image)),
      harris_options_(o.harris),
      coarse_options_(o.coarse),
      patch_radius_(o.ncc.patch_radius),
      sift_options_(o.sift),
      disk_cache_(disk_cache) {}

const std::vector<Keypoint>& ImageFeatures::harris() const {
  std::call_once(harris_once_, [&] {
    const auto t0 = PairClock::now();
    auto cached = disk_cache_ ? disk_cache_->load_harris(image_.grey, harris_options_) : std::nullopt;
    if (cached) {
      harris_ = std::move(*cached);
    } else {
      harris_ = detect_harris(image_.grey, harris_options_);
      if (disk_cache_) disk_cache_->store_harris(image_.grey, harris_options_, harris_);
    }
    account(t0, cached.has_value());
  });
  return harris_;
}

const NccPatches& ImageFeatures::ncc() const {
  const std::vector<Keypoint>& k = harris();
  std::call_once(ncc_once_, [&] {
    const auto t0 = PairClock::now();
    ncc_ = prepare_ncc(image_.grey, k, patch_radius_);
    account(t0, false);
  });
  return ncc_;
}

const CoarseLevel& ImageFeatures::coarse() const {
  std::call_once(coarse_once_, [&] {
    const auto t0 = PairClock::now();
    coarse_ = prepare_coarse(image_.grey, coarse_options_);
    account(t0, false);
  });
  return coarse_;
}

const SiftFeatures& ImageFeatures::sift() const {
  std::call_once(sift_once_, [&] {
    const auto t0 = PairClock::now();
    auto cached = disk_cache_ ? disk_cache_->load_sift(image_.grey, sift_options_) : std::nullopt;
    if (cached) {
      sift_ = std::move(*cached);
    } else {
      sift_ = describe_sift(image_.grey, sift_options_);
      if (disk_cache_) disk_cache_->store_sift(image_.grey, sift_options_, sift_);
    }
    account(t0, cached.has_value());
  });
  return sift_;
}

void ImageFeatures::account(PairClock::time_point since, bool disk_hit) const {
  std::lock_guard lock(ms_mutex_);
  ms_ += ms_since(since);
  disk_hits_ += disk_hit;
}

int ImageFeatures::disk_hits() const {
  std::lock_guard lock(ms_mutex_);
  return disk_hits_;
}

double ImageFeatures::detect_ms() const {
  std::lock_guard lock(ms_mutex_);
  return ms_;
}

}  // namespace radmatch
