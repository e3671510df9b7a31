#include "features/frame_source.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>  // the CAP_PROP_* constants (videoio runs in the codec module)

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <vector>

#include "imaging/codecs.h"
#include "imaging/image_folder.h"
#include "io/errors.h"

namespace radmatch {

void FrameSelection::check() const {
  if (every < 0) throw OptionError("every", "must be 0 (automatic) or more");
  if (from < 0) throw OptionError("frames", "the first frame must be 0 or more");
  if (to && *to < from) throw OptionError("frames", "the last frame comes before the first");
}

bool is_video_path(const std::string& path) {
  static const std::array<const char*, 10> kVideo = {".mp4", ".mov", ".avi", ".mkv", ".m4v",
                                                      ".webm", ".mpg", ".mpeg", ".mts", ".wmv"};
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return std::find(kVideo.begin(), kVideo.end(), ext) != kVideo.end();
}

namespace {

bool selected(int k, const FrameSelection& s) { return k >= s.from && (k - s.from) % s.every == 0; }
bool past_end(int k, const FrameSelection& s) { return s.to && k > *s.to; }

class FolderFrames : public FrameSource {
 public:
  FolderFrames(std::vector<std::filesystem::path> images, FrameSelection selection)
      : images_(std::move(images)), selection_(selection) {
    if (selection_.every == 0) selection_.every = 1;
  }
  int every() const override { return selection_.every; }
  std::optional<LoadedImage> next() override {
    for (int k = next_; k < static_cast<int>(images_.size()) && !past_end(k, selection_); ++k) {
      if (!selected(k, selection_)) continue;
      next_ = k + 1;
      index_ = k;
      return load_image(images_[k].string());
    }
    next_ = static_cast<int>(images_.size());
    return std::nullopt;
  }
  int index() const override { return index_; }
  std::optional<int> frame_count() const override { return static_cast<int>(images_.size()); }
  bool is_video() const override { return false; }

 private:
  std::vector<std::filesystem::path> images_;
  FrameSelection selection_;
  int next_ = 0, index_ = -1;
};

// Debian's OpenCV 4.6 fails a read() in the middle of some clips (one frame of the GoPro sample)
// and then reads on: a failed read is a lost frame only when the position moved; the clip ends
// after kMaxFailures failed reads in a row or at the container's frame count.
class VideoFrames : public FrameSource {
 public:
  VideoFrames(std::string path, FrameSelection selection)
      : path_(std::move(path)), selection_(selection), video_(imaging::video_api()) {
    handle_ = video_.open(path_.c_str());
    if (!handle_) throw InputError(path_ + ": neither an image folder nor a video that OpenCV's videoio can open");
    const double count = video_.get(handle_, cv::CAP_PROP_FRAME_COUNT);
    if (count >= 1 && count < 1e9) count_ = static_cast<int>(count);
    if (selection_.every == 0) {
      const double fps = video_.get(handle_, cv::CAP_PROP_FPS);
      selection_.every = fps > 0 && fps < 10000 ? std::max(1, static_cast<int>(std::lround(fps / kViewsPerSecond))) : 1;
    }
  }
  int every() const override { return selection_.every; }
  ~VideoFrames() override { video_.close(handle_); }
  VideoFrames(const VideoFrames&) = delete;
  VideoFrames& operator=(const VideoFrames&) = delete;
  std::optional<LoadedImage> next() override {
    cv::Mat frame;
    int failures = 0;
    while (!past_end(position_, selection_) && (!count_ || position_ < *count_)) {
      const bool wanted = selected(position_, selection_);
      const bool ok = video_.read(handle_, wanted ? 0 : 1, &frame) == 1;
      if (!ok) {
        if (++failures >= kMaxFailures) break;
        // The decoder may have consumed the frame: follow the container's position when it says so.
        const double pos = video_.get(handle_, cv::CAP_PROP_POS_FRAMES);
        if (pos > position_) {
          if (wanted) ++failed_;
          position_ = static_cast<int>(pos);
        }
        continue;
      }
      failures = 0;
      const int k = position_++;
      if (!wanted) continue;
      index_ = k;
      cv::Mat bgr = frame;
      if (frame.channels() == 4) cv::cvtColor(frame, bgr, cv::COLOR_BGRA2BGR);
      if (frame.depth() != CV_8U) frame.convertTo(bgr, CV_8U, frame.depth() == CV_16U ? 1.0 / 257 : 1.0);
      return image_from_mat(bgr.clone(), path_ + "#" + std::to_string(k));
    }
    return std::nullopt;
  }
  int index() const override { return index_; }
  int failed_frames() const override { return failed_; }
  std::optional<int> frame_count() const override { return count_; }
  bool is_video() const override { return true; }

 private:
  static constexpr int kMaxFailures = 8;
  std::string path_;
  FrameSelection selection_;
  const imaging::VideoApi& video_;
  void* handle_ = nullptr;
  std::optional<int> count_;
  int position_ = 0, index_ = -1, failed_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> open_frames(const std::string& path, const FrameSelection& selection) {
  selection.check();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path + ": no such file or folder");
  if (std::filesystem::is_directory(path, ec)) {
    auto listing = imaging::list_image_folder(path);
    if (!listing.errors.empty())
      throw IoError(listing.errors.front().folder + ": cannot list the folder: " + listing.errors.front().message);
    if (listing.images.empty()) throw InputError(path + ": the folder holds no images");
    return std::make_unique<FolderFrames>(std::move(listing.images), selection);
  }
  return std::make_unique<VideoFrames>(path, selection);
}

std::unique_ptr<FrameSource> open_image_list(const std::vector<std::string>& paths, const FrameSelection& selection) {
  selection.check();
  return std::make_unique<FolderFrames>(std::vector<std::filesystem::path>(paths.begin(), paths.end()), selection);
}

}  // namespace radmatch
