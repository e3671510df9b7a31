#include "pipeline/feature_extraction.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "features/feature_cache.h"
#include "features/image_io.h"
#include "features/keypoints.h"
#include "features/sift_matcher.h"

namespace radmatch {

FeatureExtractionResult extract_features(const std::vector<std::string>& images, const FeatureExtractionOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const FeatureDiskCache cache(o.cache_dir);
  FeatureExtractionResult result;
  result.images = static_cast<int>(images.size());
  std::atomic<size_t> next{0};
  std::mutex mutex;
  int finished = 0;
  auto work = [&] {
    for (size_t i; (i = next.fetch_add(1)) < images.size();) {
      int computed = 0, cached = 0, unwritten = 0;
      std::string error;
      try {
        const LoadedImage im = load_image(images[i]);
        if (o.harris) {
          if (cache.load_harris(im.grey, o.pair.harris)) {
            ++cached;
          } else {
            ++computed;
            unwritten += !cache.store_harris(im.grey, o.pair.harris, detect_harris(im.grey, o.pair.harris));
          }
        }
        if (o.sift) {
          if (cache.load_sift(im.grey, o.pair.sift)) {
            ++cached;
          } else {
            ++computed;
            unwritten += !cache.store_sift(im.grey, o.pair.sift, describe_sift(im.grey, o.pair.sift));
          }
        }
      } catch (const std::exception& e) {
        error = e.what();
      }
      std::lock_guard lock(mutex);
      result.computed += computed;
      result.cached += cached;
      result.unwritten += unwritten;
      if (!error.empty()) {
        ++result.failed;
        if (o.on_error) o.on_error(error);
      }
      if (o.on_progress) o.on_progress(++finished, result.images);
    }
  };
  // One image per thread: OpenCV's own parallel loops off while the workers run.
  const int cv_threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const int n = std::max(1, std::min<int>(o.jobs, static_cast<int>(images.size())));
  std::vector<std::thread> threads;
  for (int k = 1; k < n; ++k) threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
  cv::setNumThreads(cv_threads);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace radmatch
