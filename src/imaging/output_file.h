// Writing batch outputs so that no reader ever sees a half-written file: the bytes go to a
// hidden temporary name in the output's folder and are renamed into place; without overwrite
// the rename refuses to replace an existing file (RENAME_NOREPLACE, or link + unlink where the
// file system lacks it). Temporary names are registered so that a signal handler can remove
// them (TempFileRegistry::remove_all is async-signal-safe).
#pragma once

#include <atomic>
#include <span>
#include <string>

#include "io/errors.h"

namespace radmatch::imaging {

// An output failure that every further output will share (disk full, quota, read-only file
// system): a batch stops dispatching when it sees one.
struct OutputUnavailableError : IoError {
  using IoError::IoError;
};

class TempFileRegistry {
 public:
  static constexpr int kSlots = 64;
  static constexpr int kPathMax = 4096;

  // A slot holding `path` (-1 when the path is too long or every slot is taken: the file is
  // then simply not removable by a signal handler).
  int add(const std::string& path);
  void remove(int slot);
  // Unlinks every registered path. Async-signal-safe.
  void unlink_all() noexcept;
  // The abort (a second Ctrl-C): from now on no temporary file is created (begin_create refuses),
  // those being created are waited for (at most about half a second), then every registered
  // path is unlinked. A file created after unlink_all alone had scanned its slot would
  // otherwise stay behind. Async-signal-safe.
  void abort_and_unlink_all() noexcept;
  // Around the creation of a registered temporary file: false once aborted (do not create it).
  bool begin_create() noexcept;
  void end_create() noexcept;

 private:
  std::atomic<bool> aborted_{false};
  std::atomic<int> creating_{0};
  struct Slot {
    std::atomic<int> state{0};  // 0 free, 1 being filled, 2 holds a path
    char path[kPathMax];
  };
  Slot slots_[kSlots];
};

struct WriteOptions {
  bool overwrite = false;
  bool sync = false;  // fsync the file and its folder (survives power loss; slower)
  TempFileRegistry* temps = nullptr;
};

enum class WriteOutcome { Written, Exists };

// Throws OutputUnavailableError or IoError naming `path`; the temporary file is then removed.
WriteOutcome write_output_atomically(const std::string& path, std::span<const unsigned char> bytes,
                                     const WriteOptions& options);

// Marks the temporary names write_output_atomically uses (".NAME.radmatch-tmp-…").
inline constexpr const char* kTempMarker = ".radmatch-tmp-";

}  // namespace radmatch::imaging
