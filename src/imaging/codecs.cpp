#include "imaging/codecs.h"

#include <dlfcn.h>
#include <png.h>
#include <unistd.h>

#include <csetjmp>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>

// jpeglib.h needs size_t and FILE declared first.
#include <jpeglib.h>
#include <zlib.h>

#include "imaging/exif.h"
#include "io/errors.h"

namespace radmatch::imaging {

namespace {

thread_local const char* g_last_decoder = "none";

// ---------------------------------------------------------------------------------------
// The codec module (libradmatch_opencv_codecs.so, plugins/opencv_codecs.cpp).

using DecodeFn = int (*)(const unsigned char*, size_t, int, cv::Mat*, char*, size_t);
using EncodeFn = int (*)(const char*, const cv::Mat*, const int*, size_t, std::vector<unsigned char>*, char*, size_t);
using HaveWriterFn = int (*)(const char*);

struct Module {
  DecodeFn decode = nullptr;
  EncodeFn encode = nullptr;
  HaveWriterFn have_writer = nullptr;
  VideoApi video;
  std::string error;  // why it could not be loaded
};

constexpr const char* kModuleName = "libradmatch_opencv_codecs.so";

const Module& module() {
  static Module m;
  static std::once_flag once;
  std::call_once(once, [] {
    // OpenCV's decoders read their pixel limit from the environment when the module loads.
    setenv("OPENCV_IO_MAX_IMAGE_PIXELS", std::to_string(max_image_pixels()).c_str(), 0);
    // Next to the executable (the build tree), in an install's lib/radmatch/ beside its bin/
    // (cmake/install.cmake: relative, so a moved prefix works), next to the shared object that
    // holds this code when it is not the executable (the Python module, python/), then where
    // the build put it, then the loader's search path; RADMATCH_CODECS_MODULE overrides them all.
    std::vector<std::string> candidates;
    if (const char* env = std::getenv("RADMATCH_CODECS_MODULE")) candidates.emplace_back(env);
    std::error_code ec;
    const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) {
      candidates.push_back((exe.parent_path() / kModuleName).string());
      candidates.push_back((exe.parent_path() / ".." / "lib" / "radmatch" / kModuleName).string());
    }
    Dl_info self{};
    if (dladdr(reinterpret_cast<const void*>(&module), &self) && self.dli_fname && *self.dli_fname)
      candidates.push_back((std::filesystem::path(self.dli_fname).parent_path() / kModuleName).string());
#ifdef RADMATCH_CODECS_MODULE_PATH
    candidates.emplace_back(RADMATCH_CODECS_MODULE_PATH);
#endif
    candidates.emplace_back(kModuleName);
    std::string errors;
    for (const auto& c : candidates) {
      void* h = dlopen(c.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!h) {
        if (const char* e = dlerror()) errors = e;
        continue;
      }
      m.decode = reinterpret_cast<DecodeFn>(dlsym(h, "radmatch_codecs_decode"));
      m.encode = reinterpret_cast<EncodeFn>(dlsym(h, "radmatch_codecs_encode"));
      m.have_writer = reinterpret_cast<HaveWriterFn>(dlsym(h, "radmatch_codecs_have_writer"));
      m.video.open = reinterpret_cast<VideoApi::OpenFn>(dlsym(h, "radmatch_video_open"));
      m.video.read = reinterpret_cast<VideoApi::ReadFn>(dlsym(h, "radmatch_video_read"));
      m.video.get = reinterpret_cast<VideoApi::GetFn>(dlsym(h, "radmatch_video_get"));
      m.video.close = reinterpret_cast<VideoApi::CloseFn>(dlsym(h, "radmatch_video_close"));
      if (m.decode && m.encode && m.have_writer && m.video.open && m.video.read && m.video.get && m.video.close) return;
      errors = c + ": not radmatch's codec module";
      m.decode = nullptr;
      m.encode = nullptr;
      m.have_writer = nullptr;
      m.video = {};
    }
    m.error = "cannot load the image codec module " + std::string(kModuleName) + " (" + errors + ")";
  });
  return m;
}

const Module& loaded_module() {
  const Module& m = module();
  if (!m.decode) throw IoError(m.error);
  return m;
}

// ---------------------------------------------------------------------------------------
// JPEG through libjpeg(-turbo), with the defaults OpenCV's decoder uses (islow DCT, fancy
// upsampling, BGR output), so the pixels are the ones imdecode gives.

struct JpegError {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  char warning[JMSG_LENGTH_MAX] = "";  // libjpeg's first warning: corrupt data it decoded anyway
};

void jpeg_fail(j_common_ptr cinfo) {
  std::longjmp(reinterpret_cast<JpegError*>(cinfo->err)->jump, 1);
}
// Level −1 is a warning (corrupt entropy data, a premature end, extraneous bytes): libjpeg
// fills in and goes on, which would hide the damage; it counts as corruption here.
void jpeg_note(j_common_ptr cinfo, int level) {
  auto* err = reinterpret_cast<JpegError*>(cinfo->err);
  if (level == -1 && err->warning[0] == '\0') cinfo->err->format_message(cinfo, err->warning);
}

// Refuses an image whose header declares more pixels than the limit, before allocating.
void check_pixel_limit(uint64_t width, uint64_t height) {
  const uint64_t limit = max_image_pixels();
  if (width * height > limit)
    throw ImageLimitError("image is " + std::to_string(width) + "x" + std::to_string(height) + ", more than the limit of " +
                          std::to_string(limit) + " pixels (RADMATCH_MAX_PIXELS raises it)");
}

// A decoder's output image: in the caller's storage when it gives one.
cv::Mat new_image(PixelStorage* storage, int rows, int cols, int type) {
  return storage ? storage->view(rows, cols, type) : cv::Mat(rows, cols, type);
}

// Returns false when this decoder does not handle the data (CMYK, YCCK, huge) or it is
// corrupt; the caller then asks the module, which reports like imdecode does.
bool decode_jpeg(std::span<const unsigned char> bytes, int flags, cv::Mat* out, PixelStorage* storage) {
  jpeg_decompress_struct cinfo;
  JpegError err;
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = jpeg_fail;
  err.mgr.emit_message = jpeg_note;
  cv::Mat image;  // declared before setjmp: its state after a longjmp is only destroyed
  if (setjmp(err.jump)) {
    jpeg_destroy_decompress(&cinfo);
    return false;
  }
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, bytes.data(), static_cast<unsigned long>(bytes.size()));
  if (jpeg_read_header(&cinfo, TRUE) != JPEG_HEADER_OK) {
    jpeg_destroy_decompress(&cinfo);
    return false;
  }
  int channels = 0;
  if (uint64_t{cinfo.image_width} * cinfo.image_height > max_image_pixels()) {
    jpeg_destroy_decompress(&cinfo);
    check_pixel_limit(cinfo.image_width, cinfo.image_height);
  }
  if (cinfo.num_components == 1 && cinfo.jpeg_color_space == JCS_GRAYSCALE) {
    cinfo.out_color_space = JCS_GRAYSCALE;
    channels = 1;
  } else if (cinfo.num_components == 3 && (cinfo.jpeg_color_space == JCS_YCbCr || cinfo.jpeg_color_space == JCS_RGB)) {
    cinfo.out_color_space = JCS_EXT_BGR;
    channels = 3;
  } else {
    jpeg_destroy_decompress(&cinfo);
    return false;  // CMYK / YCCK: the module's decoder converts those
  }
  jpeg_start_decompress(&cinfo);
  image = new_image(storage, static_cast<int>(cinfo.output_height), static_cast<int>(cinfo.output_width), CV_8UC(channels));
  while (cinfo.output_scanline < cinfo.output_height) {
    JSAMPROW row = image.ptr<unsigned char>(static_cast<int>(cinfo.output_scanline));
    jpeg_read_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_decompress(&cinfo);
  jpeg_destroy_decompress(&cinfo);
  if (err.warning[0] != '\0') throw ImageLimitError(std::string("corrupt JPEG data (") + err.warning + ")");
  // imread applies the EXIF orientation for any flags but IMREAD_UNCHANGED.
  if (flags != cv::IMREAD_UNCHANGED) apply_exif_orientation(exif_orientation(bytes.data(), bytes.size()), &image);
  *out = image;
  return true;
}

// ---------------------------------------------------------------------------------------
// PNG through libpng: 8/16-bit grey or RGB without transparency and without an eXIf chunk
// (what photos and radmatch's own outputs are). Palette, alpha, low bit depths and EXIF go to
// the module, whose channel rules (alpha kept only with IMREAD_UNCHANGED, …) then apply.

struct PngSource {
  std::span<const unsigned char> bytes;
  size_t at = 0;
};

void png_read_memory(png_structp png, png_bytep dst, png_size_t n) {
  auto* src = static_cast<PngSource*>(png_get_io_ptr(png));
  if (src->bytes.size() - src->at < n) png_error(png, "read past the end");
  std::memcpy(dst, src->bytes.data() + src->at, n);
  src->at += n;
}
// libpng's error message, kept for the one line radmatch prints; warnings stay quiet.
void png_keep_error(png_structp png, png_const_charp message) {
  auto* error = static_cast<std::string*>(png_get_error_ptr(png));
  if (error->empty()) *error = message;
  png_longjmp(png, 1);
}
void png_quiet(png_structp, png_const_charp) {}

bool decode_png(std::span<const unsigned char> bytes, cv::Mat* out, PixelStorage* storage) {
  std::string error;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &error, png_keep_error, png_quiet);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return false;
  }
  PngSource src{bytes};
  cv::Mat image;
  std::vector<png_bytep> rows;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    // Corrupt data (a CRC, a broken stream): the module's libpng would only say the same, on
    // stderr, before failing.
    throw ImageLimitError("corrupt PNG data (" + error + ")");
  }
  png_set_read_fn(png, &src, png_read_memory);
  png_read_info(png, info);
  const int color = png_get_color_type(png, info), depth = png_get_bit_depth(png, info);
  png_bytep exif = nullptr;
  png_uint_32 exif_size = 0;
  const bool has_exif = png_get_eXIf_1(png, info, &exif_size, &exif) != 0;
  if ((color != PNG_COLOR_TYPE_GRAY && color != PNG_COLOR_TYPE_RGB) || (depth != 8 && depth != 16) ||
      png_get_valid(png, info, PNG_INFO_tRNS) || has_exif ||
      uint64_t{png_get_image_width(png, info)} * png_get_image_height(png, info) > max_image_pixels()) {
    const uint64_t w = png_get_image_width(png, info), h = png_get_image_height(png, info);
    png_destroy_read_struct(&png, &info, nullptr);
    check_pixel_limit(w, h);
    return false;
  }
  const int channels = color == PNG_COLOR_TYPE_RGB ? 3 : 1;
  if (depth == 16) png_set_swap(png);  // PNG is big-endian; cv::Mat holds native uint16
  if (channels == 3) png_set_bgr(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const int w = static_cast<int>(png_get_image_width(png, info)), h = static_cast<int>(png_get_image_height(png, info));
  image = new_image(storage, h, w, CV_MAKETYPE(depth == 16 ? CV_16U : CV_8U, channels));
  rows.resize(h);
  for (int y = 0; y < h; ++y) rows[y] = image.ptr<png_byte>(y);
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  *out = image;
  return true;
}

// A big-endian 32-bit number (PNG's lengths, sizes and CRCs).
uint32_t be32(const unsigned char* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

// Every chunk's CRC (over its type and data) against the one stored after it, up to IEND.
void check_png_crcs(std::span<const unsigned char> b) {
  size_t pos = 8;
  while (pos + 12 <= b.size()) {
    const uint32_t length = be32(&b[pos]);
    if (length > b.size() - pos - 12) throw ImageLimitError("corrupt PNG data (a chunk runs past the end)");
    const unsigned char* type = &b[pos + 4];
    const unsigned char* stored = type + 4 + length;
    const uint32_t want = be32(stored);
    if (static_cast<uint32_t>(crc32(0L, type, 4 + length)) != want)
      throw ImageLimitError("corrupt PNG data (CRC error in chunk " + std::string(reinterpret_cast<const char*>(type), 4) + ")");
    if (std::memcmp(type, "IEND", 4) == 0) return;
    pos += 12 + length;
  }
}

}  // namespace

namespace {
uint64_t limit_from_env(const char* name, uint64_t fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  const unsigned long long n = std::strtoull(v, &end, 10);
  return end && *end == '\0' && n > 0 ? n : fallback;
}
}  // namespace

uint64_t max_image_pixels() {
  static const uint64_t limit = limit_from_env("RADMATCH_MAX_PIXELS", kDefaultMaxImagePixels);
  return limit;
}

uint64_t max_image_file_bytes() {
  static const uint64_t limit = limit_from_env("RADMATCH_MAX_FILE_BYTES", kDefaultMaxImageFileBytes);
  return limit;
}

std::optional<cv::Size> declared_size(std::span<const unsigned char> bytes) {
  if (is_png_data(bytes)) {
    // The signature, then the IHDR chunk first: length, "IHDR", width, height (big-endian).
    if (bytes.size() < 24 || std::memcmp(&bytes[12], "IHDR", 4) != 0) return std::nullopt;
    const uint32_t w = be32(&bytes[16]), h = be32(&bytes[20]);
    if (w == 0 || h == 0 || w > 0x7fffffffu || h > 0x7fffffffu) return std::nullopt;
    check_pixel_limit(w, h);
    return cv::Size(static_cast<int>(w), static_cast<int>(h));
  }
  if (!is_jpeg_data(bytes)) return std::nullopt;
  jpeg_decompress_struct cinfo;
  JpegError err;
  cinfo.err = jpeg_std_error(&err.mgr);
  err.mgr.error_exit = jpeg_fail;
  err.mgr.emit_message = jpeg_note;
  if (setjmp(err.jump)) {
    jpeg_destroy_decompress(&cinfo);
    return std::nullopt;
  }
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, bytes.data(), static_cast<unsigned long>(bytes.size()));
  std::optional<cv::Size> size;
  if (jpeg_read_header(&cinfo, TRUE) == JPEG_HEADER_OK && cinfo.image_width > 0 && cinfo.image_height > 0)
    size = cv::Size(static_cast<int>(cinfo.image_width), static_cast<int>(cinfo.image_height));
  jpeg_destroy_decompress(&cinfo);
  if (size) check_pixel_limit(static_cast<uint64_t>(size->width), static_cast<uint64_t>(size->height));
  return size;
}

bool is_jpeg_data(std::span<const unsigned char> b) { return b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF; }

bool is_png_data(std::span<const unsigned char> b) {
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  return b.size() >= 8 && std::memcmp(b.data(), sig, 8) == 0;
}

cv::Mat PixelStorage::view(int rows, int cols, int type) {
  const size_t need = static_cast<size_t>(rows) * cols * CV_ELEM_SIZE(type);
  if (storage_.empty() || storage_.total() < need) {
    constexpr size_t kRow = size_t{1} << 20;  // rows of 1 MiB: no int overflow at any image size
    storage_.release();                       // the old pages go before the new ones come
    storage_.create(static_cast<int>(std::max<size_t>((need + kRow - 1) / kRow, 1)), static_cast<int>(kRow), CV_8U);
  }
  return cv::Mat(rows, cols, type, storage_.data);
}

namespace {

cv::Mat decode_with(std::span<const unsigned char> bytes, int flags, PixelStorage* storage) {
  cv::Mat out;
  const bool ours = flags == cv::IMREAD_UNCHANGED || flags == (cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
  if (ours && is_jpeg_data(bytes) && decode_jpeg(bytes, flags, &out, storage)) {
    g_last_decoder = "jpeg";
    return out;
  }
  if (ours && is_png_data(bytes) && decode_png(bytes, &out, storage)) {
    g_last_decoder = "png";
    return out;
  }
  // PNGs the module decodes (palette, alpha, EXIF): their chunks' CRCs are checked here, so
  // that damage is one line of ours rather than libpng's messages on stderr.
  if (is_png_data(bytes)) check_png_crcs(bytes);
  const Module& m = loaded_module();
  char err[512] = "";
  g_last_decoder = "module";
  const int r = m.decode(bytes.data(), bytes.size(), flags, &out, err, sizeof err);
  if (r < 0) throw cv::Exception(cv::Error::StsError, err, "imdecode", __FILE__, __LINE__);
  return out;
}

}  // namespace

cv::Mat decode_bytes(std::span<const unsigned char> bytes, int flags) { return decode_with(bytes, flags, nullptr); }

cv::Mat decode_bytes(std::span<const unsigned char> bytes, int flags, PixelStorage& storage) {
  return decode_with(bytes, flags, &storage);
}

bool encode_bytes(const std::string& ext, const cv::Mat& image, std::vector<unsigned char>* out,
                  const std::vector<int>& params) {
  const Module& m = loaded_module();
  char err[512] = "";
  const int r = m.encode(ext.c_str(), &image, params.data(), params.size(), out, err, sizeof err);
  if (r < 0) throw cv::Exception(cv::Error::StsError, err, "imencode", __FILE__, __LINE__);
  return r == 1;
}

bool have_image_writer(const std::string& filename) { return loaded_module().have_writer(filename.c_str()) == 1; }

const VideoApi& video_api() { return loaded_module().video; }

const char* last_decoder() { return g_last_decoder; }

}  // namespace radmatch::imaging
