#include "io/input_file.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "io/errors.h"
#include "io/paths.h"

namespace radmatch {
namespace {
constexpr int kPipeWaitMs = 10000;
}  // namespace

bool is_pipe(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISFIFO(st.st_mode);
}

void require_input_file(const std::string& path, uintmax_t max_bytes) {
  if (is_pipe(path)) return;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISDIR(st.st_mode) && !S_ISREG(st.st_mode))
    throw InputError(path + ": not a regular file or a pipe (a device or socket)");
  require_regular_file(path, max_bytes);
}

std::vector<unsigned char> read_pipe(const std::string& path, uintmax_t max_bytes) {
  // Opened without blocking (a named pipe with no writer would block the open forever), then
  // waited on until its first bytes or its end, at most kPipeWaitMs: a writer that opens it
  // later (`cat a.jpg > pipe &`) is waited for, none at all is no hang.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw InputError(path + ": cannot read: " + std::strerror(errno));
  pollfd wait{fd, POLLIN, 0};
  int ready = 0;
  do ready = ::poll(&wait, 1, kPipeWaitMs);
  while (ready < 0 && errno == EINTR);
  if (ready == 0) {
    ::close(fd);
    throw InputError(path + ": a pipe that nothing was written to within " + std::to_string(kPipeWaitMs / 1000) +
                     " s (no writer)");
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  std::vector<unsigned char> bytes;
  constexpr size_t kChunk = size_t{1} << 16;
  for (;;) {
    const size_t have = bytes.size();
    bytes.resize(have + kChunk);
    const ssize_t n = ::read(fd, bytes.data() + have, kChunk);
    if (n < 0 && errno == EINTR) {
      bytes.resize(have);
      continue;
    }
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      throw InputError(path + ": cannot read: " + std::strerror(e));
    }
    bytes.resize(have + static_cast<size_t>(n));
    if (n == 0) break;
    if (max_bytes > 0 && bytes.size() > max_bytes) {
      ::close(fd);
      throw InputError(path + ": more than the limit of " + std::to_string(max_bytes) + " bytes");
    }
  }
  ::close(fd);
  if (bytes.empty()) throw InputError(path + ": an empty pipe (nothing was written to it)");
  return bytes;
}

std::unique_ptr<std::istream> open_text_input(const std::string& path) {
  require_input_file(path);
  if (is_pipe(path)) {
    const std::vector<unsigned char> bytes = read_pipe(path, kMaxPipedTextBytes);
    return std::make_unique<std::istringstream>(std::string(bytes.begin(), bytes.end()));
  }
  auto in = std::make_unique<std::ifstream>(path);
  if (!*in) throw InputError(path + ": cannot open: " + std::strerror(errno));
  return in;
}

}  // namespace radmatch
