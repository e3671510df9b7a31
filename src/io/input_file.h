// Inputs named on the command line: a regular file, or a pipe (a shell's process substitution
// `<(cat a.jpg)`, a named pipe), which cannot be measured or seeked and is read to its end,
// within the same bound as a file. Folders, devices and sockets are refused (a folder walk never
// gets here: it takes regular files only).
#pragma once

#include <cstdint>
#include <istream>
#include <memory>
#include <string>
#include <vector>

namespace radmatch {

// The bound on a text input read from a pipe (a matches, pairs or report file): its bytes are
// held in memory at once, where a regular file is read a line at a time.
inline constexpr uintmax_t kMaxPipedTextBytes = uintmax_t{1} << 30;  // 1 GiB

// True when `path` (links followed) is a pipe.
bool is_pipe(const std::string& path);

// As require_regular_file (io/paths.h), except that a pipe passes: throws InputError "PATH: no
// such file", "PATH: is a folder, not a file", "PATH: not a regular file or a pipe (a device or
// socket)", or, for a regular file larger than `max_bytes` > 0, "PATH: N bytes, more than the
// limit of M".
void require_input_file(const std::string& path, uintmax_t max_bytes = 0);

// Every byte of the pipe at `path`; throws InputError "PATH: more than the limit of M bytes" past
// `max_bytes`, "PATH: an empty pipe (nothing was written to it)" when it ends at once, and "PATH:
// a pipe that nothing was written to within 10 s (no writer)" rather than block for ever on a
// named pipe no process writes to.
std::vector<unsigned char> read_pipe(const std::string& path, uintmax_t max_bytes);

// A text input as a stream: the file itself, or the pipe's bytes (at most kMaxPipedTextBytes).
// Throws as require_input_file, and "PATH: cannot open: REASON".
std::unique_ptr<std::istream> open_text_input(const std::string& path);

}  // namespace radmatch
