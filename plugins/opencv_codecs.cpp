// libradmatch_opencv_codecs.so: OpenCV's imgcodecs (and videoio, for calibrate's video input)
// behind C functions, loaded by
// src/imaging/codecs.cpp on first use (so that radmatch does not pay imgcodecs' start-up
// unless it needs a format it does not decode itself, or writes an image).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <cstdio>
#include <string>
#include <vector>

extern "C" {

// 1 on success (out holds the image), 0 when the data is not an image (out empty), -1 on an
// OpenCV exception (err holds its message).
__attribute__((visibility("default"))) int radmatch_codecs_decode(const unsigned char* data, size_t size, int flags,
                                                                  cv::Mat* out, char* err, size_t err_size) {
  try {
    const cv::Mat buffer(1, static_cast<int>(size), CV_8U, const_cast<unsigned char*>(data));
    *out = cv::imdecode(buffer, flags);
    return out->empty() ? 0 : 1;
  } catch (const cv::Exception& e) {
    std::snprintf(err, err_size, "%s", e.err.c_str());
    return -1;
  }
}

__attribute__((visibility("default"))) int radmatch_codecs_encode(const char* ext, const cv::Mat* image,
                                                                  const int* params, size_t n_params,
                                                                  std::vector<unsigned char>* out, char* err,
                                                                  size_t err_size) {
  try {
    const std::vector<int> p(params, params + n_params);
    return cv::imencode(ext, *image, *out, p) ? 1 : 0;
  } catch (const cv::Exception& e) {
    std::snprintf(err, err_size, "%s", e.err.c_str());
    return -1;
  }
}

__attribute__((visibility("default"))) int radmatch_codecs_have_writer(const char* filename) {
  try {
    return cv::haveImageWriter(filename) ? 1 : 0;
  } catch (const cv::Exception&) {
    return 0;
  }
}

// A cv::VideoCapture on the file (FFmpeg first, then any backend), or null.
__attribute__((visibility("default"))) void* radmatch_video_open(const char* path) {
  try {
    auto* capture = new cv::VideoCapture();
    if (capture->open(path, cv::CAP_FFMPEG) || capture->open(path)) return capture;
    delete capture;
  } catch (const cv::Exception&) {
  }
  return nullptr;
}

__attribute__((visibility("default"))) int radmatch_video_read(void* handle, int grab_only, cv::Mat* out) {
  try {
    auto* capture = static_cast<cv::VideoCapture*>(handle);
    if (grab_only) return capture->grab() ? 1 : 0;
    return capture->read(*out) && !out->empty() ? 1 : 0;
  } catch (const cv::Exception&) {
    return 0;
  }
}

__attribute__((visibility("default"))) double radmatch_video_get(void* handle, int property) {
  try {
    return static_cast<cv::VideoCapture*>(handle)->get(property);
  } catch (const cv::Exception&) {
    return 0.0;
  }
}

__attribute__((visibility("default"))) void radmatch_video_close(void* handle) {
  delete static_cast<cv::VideoCapture*>(handle);
}

}  // extern "C"
