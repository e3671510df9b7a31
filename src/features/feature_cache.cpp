#include "features/feature_cache.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <utility>

#include "io/atomic_file.h"
#include "io/errors.h"

namespace radmatch {

namespace {

namespace fs = std::filesystem;

constexpr char kMagic[8] = {'R', 'M', 'F', 'C', 'A', 'C', 'H', '2'};

// FNV-1a, 64 bits, continued from `h`.
uint64_t fnv1a(const void* data, size_t n, uint64_t h = 1469598103934665603ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}
uint64_t fnv1a(const std::string& s) { return fnv1a(s.data(), s.size()); }

// What the features of an image depend on, as text: its pixels (the decoded grey image, so a
// file replaced by another with the same name, size and time is a miss, and a copy under
// another name a hit), its size, the kind of features and the detector's options.
std::string key_of(const cv::Mat& grey, const std::string& kind_and_options) {
  if (grey.empty() || grey.type() != CV_8UC1) return {};
  uint64_t h = 1469598103934665603ull;
  for (int y = 0; y < grey.rows; ++y) h = fnv1a(grey.ptr(y), static_cast<size_t>(grey.cols), h);
  char pixels[64];
  std::snprintf(pixels, sizeof pixels, "%dx%d %016llx", grey.cols, grey.rows, static_cast<unsigned long long>(h));
  return std::string(pixels) + "\n" + kind_and_options;
}

std::string harris_key(const HarrisOptions& o) {
  return "harris " + std::to_string(o.max_points) + " " + std::to_string(o.grid_cells) + " " +
         std::to_string(o.cell_share) + " " + std::to_string(o.quality) + " " + std::to_string(o.block_size) + " " +
         std::to_string(o.nms_radius) + " " + std::to_string(o.max_working_side);
}

std::string sift_key(const SiftOptions& o) {
  return "sift " + std::to_string(o.max_features) + " " + std::to_string(o.max_working_side) + " " + CV_VERSION;
}

std::string file_for(const std::string& dir, const std::string& key, const char* ext) {
  char name[32];
  std::snprintf(name, sizeof name, "%016llx.%s", static_cast<unsigned long long>(fnv1a(key)), ext);
  return (fs::path(dir) / name).string();
}

// Little helpers over a byte string.
template <typename T>
void put(std::string* out, const T& v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof v);
}
struct Reader {
  const std::string& s;
  size_t at = 0;
  template <typename T>
  bool get(T* v) {
    if (s.size() - at < sizeof(T)) return false;
    std::memcpy(v, s.data() + at, sizeof(T));
    at += sizeof(T);
    return true;
  }
  bool bytes(void* dst, size_t n) {
    if (s.size() - at < n) return false;
    std::memcpy(dst, s.data() + at, n);
    at += n;
    return true;
  }
};

std::string header(const std::string& key) {
  std::string out(kMagic, sizeof kMagic);
  put(&out, static_cast<uint64_t>(key.size()));
  out += key;
  return out;
}

void put_keypoints(std::string* out, const std::vector<Keypoint>& kps) {
  put(out, static_cast<uint64_t>(kps.size()));
  for (const Keypoint& k : kps) {
    put(out, k.px.x());
    put(out, k.px.y());
    put(out, k.response);
  }
}

// Files larger than this are not cache files of ours (8000 SIFT features take 4.2 MB).
constexpr uintmax_t kMaxFileBytes = 256ull << 20;

// The file's body after a header that matches `key`, its checksum verified; nullopt on a miss,
// a damaged file or anything that is not a regular file of a plausible size.
std::optional<std::string> read_body(const std::string& file, const std::string& key) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec) || fs::file_size(file, ec) > kMaxFileBytes || ec) return std::nullopt;
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string h = header(key);
  if (s.size() < h.size() + sizeof(uint64_t) || s.compare(0, h.size(), h) != 0) return std::nullopt;
  uint64_t checksum = 0;
  std::memcpy(&checksum, s.data() + s.size() - sizeof checksum, sizeof checksum);
  s.resize(s.size() - sizeof checksum);
  if (fnv1a(s) != checksum) return std::nullopt;
  return s.substr(h.size());
}

// Keypoints with finite coordinates inside the image (the centre of the top-left pixel is
// (0, 0)) and a finite response; anything else is a damaged file.
bool get_keypoints(Reader* r, const cv::Size& image, std::vector<Keypoint>* kps) {
  uint64_t n = 0;
  if (!r->get(&n) || n > (r->s.size() - r->at) / (2 * sizeof(double) + sizeof(float))) return false;
  kps->resize(n);
  for (Keypoint& k : *kps) {
    double x, y;
    if (!r->get(&x) || !r->get(&y) || !r->get(&k.response)) return false;
    if (!(x >= -0.5 && x <= image.width - 0.5 && y >= -0.5 && y <= image.height - 0.5) || !std::isfinite(k.response))
      return false;
    k.px = {x, y};
  }
  return true;
}

// Writes header + body + the checksum of both; false if the file could not be written (a
// cache that cannot be written costs time, not results: the features are in memory).
bool store(const std::string& file, std::string content) {
  put(&content, fnv1a(content));
  try {
    write_file_atomically(file, content);
    return true;
  } catch (const IoError&) {
    return false;
  }
}

}  // namespace

FeatureDiskCache::FeatureDiskCache(std::string dir) : dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_, ec)) throw IoError(dir_ + ": cannot create the feature cache folder");
}

std::optional<std::vector<Keypoint>> FeatureDiskCache::load_harris(const cv::Mat& grey, const HarrisOptions& o) const {
  const std::string key = key_of(grey, harris_key(o));
  if (key.empty()) return std::nullopt;
  const auto body = read_body(file_for(dir_, key, "harris"), key);
  if (!body) return std::nullopt;
  Reader r{*body};
  std::vector<Keypoint> kps;
  if (!get_keypoints(&r, grey.size(), &kps) || r.at != body->size()) return std::nullopt;
  return kps;
}

bool FeatureDiskCache::store_harris(const cv::Mat& grey, const HarrisOptions& o, const std::vector<Keypoint>& kps) const {
  const std::string key = key_of(grey, harris_key(o));
  if (key.empty()) return false;
  std::string out = header(key);
  put_keypoints(&out, kps);
  return store(file_for(dir_, key, "harris"), std::move(out));
}

std::optional<SiftFeatures> FeatureDiskCache::load_sift(const cv::Mat& grey, const SiftOptions& o) const {
  const std::string key = key_of(grey, sift_key(o));
  if (key.empty()) return std::nullopt;
  const auto body = read_body(file_for(dir_, key, "sift"), key);
  if (!body) return std::nullopt;
  Reader r{*body};
  SiftFeatures f;
  int32_t rows = 0, cols = 0, type = 0;
  if (!get_keypoints(&r, grey.size(), &f.kps) || !r.get(&rows) || !r.get(&cols) || !r.get(&type)) return std::nullopt;
  // SIFT descriptors: 128 finite floats a keypoint.
  if (rows < 0 || (rows > 0 && (cols != 128 || type != CV_32F)) || static_cast<size_t>(rows) != f.kps.size())
    return std::nullopt;
  if (rows > 0) {
    f.desc.create(rows, cols, type);
    if (!r.bytes(f.desc.data, f.desc.total() * f.desc.elemSize()) || !cv::checkRange(f.desc)) return std::nullopt;
  }
  if (r.at != body->size()) return std::nullopt;
  return f;
}

bool FeatureDiskCache::store_sift(const cv::Mat& grey, const SiftOptions& o, const SiftFeatures& f) const {
  const std::string key = key_of(grey, sift_key(o));
  if (key.empty()) return false;
  if (!f.desc.empty() && (f.desc.type() != CV_32F || static_cast<size_t>(f.desc.rows) != f.kps.size())) return false;
  std::string out = header(key);
  put_keypoints(&out, f.kps);
  const cv::Mat d = f.desc.isContinuous() ? f.desc : f.desc.clone();
  put(&out, static_cast<int32_t>(d.rows));
  put(&out, static_cast<int32_t>(d.cols));
  put(&out, static_cast<int32_t>(d.empty() ? CV_32F : d.type()));
  out.append(reinterpret_cast<const char*>(d.data), d.total() * d.elemSize());
  return store(file_for(dir_, key, "sift"), std::move(out));
}

}  // namespace radmatch
