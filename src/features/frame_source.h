// The views of one camera that `radmatch calibrate` works on, one at a time: the frames of a
// video file (any container and codec OpenCV's videoio reads, FFmpeg backend) or the images of a
// folder (by name, imaging/image_folder.h). Frames are streamed: at most one is decoded at a time.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "features/image_io.h"

namespace radmatch {

inline constexpr double kViewsPerSecond = 6.0;

struct FrameSelection {
  // Keep frame k when (k − from) % every == 0. 0: automatic, 1 for a folder, and for a video the
  // step closest to kViewsPerSecond views a second (5 at 29.97 fps).
  int every = 1;
  int from = 0;             // first frame (0-based, of the video or of the folder's sorted images)
  std::optional<int> to;    // last frame, inclusive; none: to the end

  // Throws OptionError ("every", "frames") for every < 0, from < 0 or to < from.
  void check() const;
};

// Does the path name a video by its extension (.mp4 .mov .avi .mkv .m4v .webm .mpg .mpeg .mts .wmv),
// case-insensitive?
bool is_video_path(const std::string& path);

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The next selected frame, or none at the end. Its `path` is the file, or "VIDEO#k" for frame k
  // of a video. A folder's image that cannot be decoded throws InputError naming it; a video frame
  // that fails to decode is skipped and counted (failed_frames()), not the end of the clip.
  virtual std::optional<LoadedImage> next() = 0;
  // The frame number of the last frame next() returned.
  virtual int index() const = 0;
  // The step between the frames returned (FrameSelection::every, resolved when automatic).
  virtual int every() const = 0;
  virtual int failed_frames() const { return 0; }
  // Frames in the input, when known (a video's count from its container may be approximate).
  virtual std::optional<int> frame_count() const = 0;
  virtual bool is_video() const = 0;
};

// A folder (its images, not recursive) or a video file. Throws InputError naming the path: no
// such file, a folder without images, a file that is neither an image folder nor a video OpenCV
// can open.
std::unique_ptr<FrameSource> open_frames(const std::string& path, const FrameSelection& selection);
// The given image files, in this order.
std::unique_ptr<FrameSource> open_image_list(const std::vector<std::string>& paths, const FrameSelection& selection);

}  // namespace radmatch
