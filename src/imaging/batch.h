// Batches of image warps: planning (which inputs, which outputs, mirroring the input tree)
// and running (a pool of workers, each reading, decoding, remapping, encoding and writing
// whole images, one at a time, with the remap tables shared).
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "imaging/image_file.h"
#include "imaging/output_file.h"
#include "imaging/remap_table.h"
#include "io/errors.h"

namespace radmatch::imaging {

struct BatchItem {
  std::string input, output;
  cv::Mat pixels;  // already decoded (a video's frame; `input` names it): not read from `input`
};

struct BatchIssue {
  std::string path, message;  // message is a whole line naming the file
  bool output_side = false;   // a failure to write (else a failure to read the input)
};

struct BatchPlan {
  std::vector<BatchItem> todo;
  std::vector<BatchItem> existing;  // outputs already there, kept (no overwrite)
  std::vector<BatchIssue> failed;   // inputs that cannot be read at all (missing, unreadable folder)
  int ignored = 0;                  // files in the folders that are not images by their names
};

// plan_batch's refusals; what() names the output and the problem (not how to avoid it, which
// depends on the caller's options).
struct PlanError : InputError {
  enum class Kind { SharedOutput, OutputIsInput, LinkInOutput, LinkIntoInput };
  PlanError(Kind k, const std::string& message) : InputError(message), kind(k) {}
  Kind kind;
};

struct PlanOptions {
  std::string out_dir;
  bool recursive = false;
  bool overwrite = false;
};

// Files are taken as given (they must be images by name); folders contribute their images
// (hidden names skipped; subfolders with `recursive`, except the output folder). A file's
// output is OUT/NAME, a folder's files go to OUT/PATH-RELATIVE-TO-THE-FOLDER.
// Throws PlanError when an output is one of the inputs, two inputs share an output, a folder
// in the output folder is a symbolic link, or the output folder is reached through a symbolic
// link into an input folder's tree (a link elsewhere is followed).
BatchPlan plan_batch(const std::vector<std::string>& inputs, const PlanOptions& options);

struct StageSeconds {
  double read = 0, decode = 0, table = 0, remap = 0, encode = 0, write = 0;  // table: building or waiting for one
  double total() const { return read + decode + table + remap + encode + write; }
};

struct BatchOptions {
  int jobs = 1;
  Interpolation interp = Interpolation::Linear;
  EncodeSettings encode;
  bool overwrite = false;
  bool sync = false;
  const std::atomic<bool>* stop = nullptr;  // e.g. set by a SIGINT handler: no new images
  TempFileRegistry* temps = nullptr;
  // One line per failed image (serialised; called from worker threads).
  std::function<void(const std::string& line)> on_error;
  // The wording of an image size's error (e.g. a FitError in the caller's terms); default what().
  std::function<std::string(const InputError& error)> describe_error;
  // From the calling thread about ten times a second, and once at the end.
  std::function<void(int finished, int total)> on_progress;
};

struct BatchResult {
  int done = 0;
  int skipped = 0;      // the output appeared meanwhile (without overwrite): kept
  int not_started = 0;  // after a stop
  std::vector<BatchIssue> failures;
  bool interrupted = false;          // the stop flag was raised
  std::string unavailable;           // set when outputs became impossible (disk full, read-only)
  StageSeconds seconds;              // summed over workers
  double wall_seconds = 0;
};

BatchResult run_batch(const std::vector<BatchItem>& items, RemapTableCache& tables, const BatchOptions& options);

}  // namespace radmatch::imaging
