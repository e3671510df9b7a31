#include "imaging/output_file.h"

#include <time.h>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace radmatch::imaging {

int TempFileRegistry::add(const std::string& path) {
  if (path.size() + 1 > kPathMax) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (!slots_[i].state.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(slots_[i].path, path.c_str(), path.size() + 1);
    slots_[i].state.store(2, std::memory_order_release);
    return i;
  }
  return -1;
}

void TempFileRegistry::remove(int slot) {
  if (slot >= 0 && slot < kSlots) slots_[slot].state.store(0, std::memory_order_release);
}

void TempFileRegistry::unlink_all() noexcept {
  for (Slot& s : slots_)
    if (s.state.load(std::memory_order_acquire) == 2) ::unlink(s.path);
}

bool TempFileRegistry::begin_create() noexcept {
  creating_.fetch_add(1);  // before the check: an abort that sees 0 here sees no creation to come
  if (!aborted_.load()) return true;
  creating_.fetch_sub(1);
  return false;
}

void TempFileRegistry::end_create() noexcept { creating_.fetch_sub(1); }

void TempFileRegistry::abort_and_unlink_all() noexcept {
  aborted_.store(true);
  const struct timespec ms = {0, 1000000};
  for (int k = 0; k < 500 && creating_.load() > 0; ++k) ::nanosleep(&ms, nullptr);
  unlink_all();
}

namespace {

bool unavailable(int e) { return e == ENOSPC || e == EDQUOT || e == EROFS; }

[[noreturn]] void fail(const std::string& path, const std::string& what, int e) {
  const std::string message = path + ": " + what + ": " + std::strerror(e);
  if (unavailable(e)) throw OutputUnavailableError(message);
  throw IoError(message);
}

std::string temp_name_for(const std::filesystem::path& target) {
  static std::atomic<unsigned> counter{0};
  std::string name = ".";
  name += target.filename().string();
  name += kTempMarker;
  name += std::to_string(::getpid());
  name += "-";
  name += std::to_string(counter.fetch_add(1));
  return (target.parent_path() / name).string();
}

// Writes all bytes to a new file; returns 0 or the errno of the failure (EINTR: the run was
// aborted, TempFileRegistry::abort_and_unlink_all, and no file was created).
int write_new_file(const std::string& tmp, std::span<const unsigned char> bytes, bool sync, TempFileRegistry* temps) {
  if (temps && !temps->begin_create()) return EINTR;
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  const int open_error = errno;
  if (temps) temps->end_create();
  if (fd < 0) return open_error;
  size_t done = 0;
  int error = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      error = errno;
      break;
    }
    done += static_cast<size_t>(n);
  }
  if (!error && sync && ::fsync(fd) != 0) error = errno;
  if (::close(fd) != 0 && !error) error = errno;
  return error;
}

void sync_folder(const std::filesystem::path& folder) {
  const int fd = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// Moves tmp to path without replacing an existing path: 0, EEXIST or another errno.
int rename_no_replace(const std::string& tmp, const std::string& path) {
  if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, path.c_str(), RENAME_NOREPLACE) == 0) return 0;
  if (errno != EINVAL && errno != ENOSYS) return errno;
  // A file system without RENAME_NOREPLACE: link() refuses existing targets too.
  if (::link(tmp.c_str(), path.c_str()) != 0) return errno;
  ::unlink(tmp.c_str());
  return 0;
}

}  // namespace

WriteOutcome write_output_atomically(const std::string& path, std::span<const unsigned char> bytes,
                                     const WriteOptions& options) {
  const std::filesystem::path target(path);
  const std::string tmp = temp_name_for(target);
  const int slot = options.temps ? options.temps->add(tmp) : -1;
  struct Cleanup {
    TempFileRegistry* temps;
    int slot;
    const std::string& tmp;
    bool remove_file = true;
    ~Cleanup() {
      if (remove_file) ::unlink(tmp.c_str());
      if (temps) temps->remove(slot);
    }
  } cleanup{options.temps, slot, tmp};

  if (const int e = write_new_file(tmp, bytes, options.sync, options.temps)) fail(path, "cannot write", e);
  if (options.overwrite) {
    if (::rename(tmp.c_str(), path.c_str()) != 0) fail(path, "cannot write", errno);
  } else {
    const int e = rename_no_replace(tmp, path);
    if (e == EEXIST) return WriteOutcome::Exists;  // the temporary file is removed
    if (e) fail(path, "cannot write", e);
  }
  cleanup.remove_file = false;
  if (options.sync) sync_folder(target.parent_path());
  return WriteOutcome::Written;
}

}  // namespace radmatch::imaging
