#include "pipeline/feature_store.h"

#include <chrono>

#include "io/errors.h"

namespace radmatch {

FeatureStore::FeatureStore(const std::vector<std::string>& images, const PairOptions& options,
                           const std::string& disk_cache_dir)
    : options_(options) {
  if (!disk_cache_dir.empty()) disk_cache_ = std::make_unique<FeatureDiskCache>(disk_cache_dir);
  for (const auto& p : images) slots_.emplace(p, std::make_unique<Slot>());
}

FeatureStore::Slot& FeatureStore::slot(const std::string& path) {
  std::lock_guard lock(mutex_);
  auto& s = slots_[path];
  if (!s) s = std::make_unique<Slot>();
  return *s;
}

const ImageFeatures& FeatureStore::get(const std::string& path) {
  Slot& s = slot(path);
  std::call_once(s.once, [&] {
    const auto t0 = std::chrono::steady_clock::now();
    try {
      LoadedImage im = load_image(path);
      im.colour.release();  // only the grey image is worked on; many images stay in memory
      s.features = std::make_unique<ImageFeatures>(std::move(im), options_, disk_cache_.get());
    } catch (const std::exception& e) {
      s.error = e.what();
    }
    s.load_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  });
  if (!s.error.empty()) throw InputError(s.error);
  return *s.features;
}

double FeatureStore::decode_ms() const {
  std::lock_guard lock(mutex_);
  double ms = 0.0;
  for (const auto& [p, s] : slots_) ms += s->load_ms;
  return ms;
}

double FeatureStore::feature_ms() const {
  std::lock_guard lock(mutex_);
  double ms = 0.0;
  for (const auto& [p, s] : slots_)
    if (s->features) ms += s->features->detect_ms();
  return ms;
}

int FeatureStore::size() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(slots_.size());
}

int FeatureStore::disk_hits() const {
  std::lock_guard lock(mutex_);
  int n = 0;
  for (const auto& [p, s] : slots_)
    if (s->features) n += s->features->disk_hits();
  return n;
}

}  // namespace radmatch
