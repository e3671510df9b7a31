#include "imaging/batch.h"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <utility>

#include "imaging/image_folder.h"
#include "io/errors.h"
#include "io/paths.h"

namespace fs = std::filesystem;

namespace radmatch::imaging {
namespace {

struct Planner {
  const PlanOptions& options;
  BatchPlan plan;
  std::vector<BatchItem> items;

  void add_folder(const std::string& root) {
    FolderWalkOptions walk;
    walk.recursive = options.recursive;
    walk.skip_folder = [&](const fs::path& dir) { return same_file(dir.string(), options.out_dir); };
    const FolderListing listing = list_image_folder(root, walk);
    for (const auto& e : listing.errors)
      plan.failed.push_back({e.folder, e.folder + ": cannot read folder: " + e.message, false});
    for (const auto& image : listing.images)
      items.push_back({image.string(), (fs::path(options.out_dir) / image.lexically_relative(root)).string(), {}});
    plan.ignored += listing.ignored;
  }

  void add_input(const std::string& input) {
    std::error_code ec;
    const fs::file_status st = fs::status(input, ec);
    if (ec || !fs::exists(st)) {
      plan.failed.push_back({input, input + ": no such file or folder", false});
    } else if (fs::is_directory(st)) {
      add_folder(input);
    } else if (!image_format_for(input)) {
      plan.failed.push_back(
          {input, input + ": not an image by its name (expected .jpg, .jpeg, .png, .tif, .tiff or .bmp)", false});
    } else {
      items.push_back({input, (fs::path(options.out_dir) / fs::path(input).filename()).string(), {}});
    }
  }
};

// An output folder reached through a symbolic link (a scratch disk) is followed, unless it
// resolves into the tree of an input folder: its outputs would land among the inputs (and the
// walk, which skips the output folder, would leave that folder's images out).
void refuse_link_into_inputs(const std::vector<std::string>& inputs, const std::string& out_dir) {
  if (out_dir.empty()) return;
  std::error_code ec;
  const fs::path spelled = fs::absolute(out_dir, ec).lexically_normal();
  bool through_link = false;
  fs::path prefix;
  for (const auto& part : spelled) {
    prefix /= part;
    through_link = through_link || fs::is_symlink(prefix, ec);
  }
  if (!through_link) return;
  const fs::path resolved = fs::weakly_canonical(spelled, ec);
  if (ec) return;
  for (const auto& in : inputs) {
    if (!fs::is_directory(in, ec)) continue;
    const fs::path root = fs::canonical(in, ec);
    if (ec) continue;
    const fs::path rel = resolved.lexically_relative(root);
    if (!rel.empty() && *rel.begin() != "..")
      throw PlanError(PlanError::Kind::LinkIntoInput, out_dir + ": a symbolic link to " + resolved.string() +
                                                          ", inside the input folder " + in);
  }
}

}  // namespace

BatchPlan plan_batch(const std::vector<std::string>& inputs, const PlanOptions& options) {
  refuse_link_into_inputs(inputs, options.out_dir);
  Planner p{options, {}, {}};
  for (const auto& in : inputs) p.add_input(in);

  // An output that is one of the inputs is refused, whatever the path spelling (io/paths.h).
  InputFiles input_files;
  for (const auto& item : p.items) input_files.add(item.input);
  std::map<std::string, std::string> output_owner;
  std::set<std::string> folders_checked;
  for (const auto& item : p.items) {
    // A symbolic link to a folder inside the output folder would send outputs out of it.
    const fs::path rel = fs::path(item.output).lexically_relative(options.out_dir).parent_path();
    fs::path at = options.out_dir;
    for (const auto& part : rel) {
      at /= part;
      if (!folders_checked.insert(at.string()).second) continue;
      std::error_code ec;
      if (fs::is_symlink(at, ec))
        throw PlanError(PlanError::Kind::LinkInOutput, at.string() + ": a symbolic link inside the output folder (to " +
                                                           fs::read_symlink(at, ec).string() +
                                                           "): outputs would land outside it");
    }
    const std::string key = fs::path(item.output).lexically_normal().string();
    auto [it, fresh] = output_owner.emplace(key, item.input);
    if (!fresh)
      throw PlanError(PlanError::Kind::SharedOutput,
                      item.output + ": two inputs would be written here (" + it->second + " and " + item.input + ")");
    if (file_id(item.output)) {
      if (input_files.overwritten_by(item.output))
        throw PlanError(PlanError::Kind::OutputIsInput, item.output + ": the output would replace an input");
      if (!options.overwrite) {
        p.plan.existing.push_back(item);
        continue;
      }
    }
    p.plan.todo.push_back(item);
  }
  return p.plan;
}

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point& t) {
  const Clock::time_point now = Clock::now();
  const double s = std::chrono::duration<double>(now - t).count();
  t = now;
  return s;
}

enum class Outcome { Done, Skipped, Failed, Abandoned };

struct Runner {
  Runner(const std::vector<BatchItem>& i, RemapTableCache& t, const BatchOptions& o) : items(i), tables(t), options(o) {}
  const std::vector<BatchItem>& items;
  RemapTableCache& tables;
  const BatchOptions& options;

  std::atomic<size_t> next{0};
  std::atomic<int> finished{0};
  std::atomic<bool> halt{false};  // outputs became impossible
  std::mutex mutex;               // guards result and the folders set
  std::condition_variable wake;
  int running = 0;
  BatchResult result;
  std::set<std::string> folders;  // output folders known to exist

  bool stopping() const { return halt.load() || (options.stop && options.stop->load()); }

  void ensure_folder(const fs::path& folder, const std::string& output) {
    if (folder.empty()) return;
    {
      std::lock_guard lock(mutex);
      if (folders.count(folder.string())) return;
    }
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) {
      const std::string message = output + ": cannot create folder " + folder.string() + ": " + ec.message();
      const int e = ec.value();
      if (e == ENOSPC || e == EDQUOT || e == EROFS) throw OutputUnavailableError(message);
      throw IoError(message);
    }
    std::lock_guard lock(mutex);
    folders.insert(folder.string());
  }

  // What a worker keeps from image to image (see PixelStorage: fresh buffers per image cost
  // a sixth of the work in page faults, and more with two workers).
  struct Buffers {
    std::vector<unsigned char> bytes, encoded;
    PixelStorage src, dst;
  };

  Outcome process(const BatchItem& item, Buffers& b, StageSeconds& s) {
    Clock::time_point t = Clock::now();
    cv::Mat src = item.pixels;
    if (src.empty()) {
      read_file_bytes(item.input, b.bytes);
      s.read += seconds_since(t);
      src = decode_image(b.bytes, item.input, b.src);
      s.decode += seconds_since(t);
    }
    if (stopping()) return Outcome::Abandoned;
    std::shared_ptr<const RemapTable> table;
    try {
      table = tables.get(src.cols, src.rows);
    } catch (const InputError& e) {
      // The size's problem, named by this file.
      throw InputError(item.input + ": " + (options.describe_error ? options.describe_error(e) : e.what()));
    }
    s.table += seconds_since(t);
    cv::Mat dst = b.dst.view(table->frame().height, table->frame().width, src.type());
    table->apply(src, dst, options.interp);
    s.remap += seconds_since(t);
    if (stopping()) return Outcome::Abandoned;
    const auto format = image_format_for(item.output);
    if (!format) throw InputError(item.output + ": not an image name");
    encode_image(dst, *format, options.encode, item.output, b.encoded);
    s.encode += seconds_since(t);
    ensure_folder(fs::path(item.output).parent_path(), item.output);
    WriteOptions w;
    w.overwrite = options.overwrite;
    w.sync = options.sync;
    w.temps = options.temps;
    const WriteOutcome written = write_output_atomically(item.output, b.encoded, w);
    s.write += seconds_since(t);
    return written == WriteOutcome::Written ? Outcome::Done : Outcome::Skipped;
  }

  void fail(const BatchItem& item, const std::string& line, bool output_side) {
    {
      std::lock_guard lock(mutex);
      result.failures.push_back({item.input, line, output_side});
      if (options.on_error) options.on_error(line);
    }
  }

  void work() {
    Buffers buffers;
    StageSeconds s;
    while (!stopping()) {
      const size_t i = next.fetch_add(1);
      if (i >= items.size()) break;
      const BatchItem& item = items[i];
      Outcome outcome = Outcome::Failed;
      try {
        outcome = process(item, buffers, s);
      } catch (const OutputUnavailableError& e) {
        fail(item, e.what(), true);
        std::lock_guard lock(mutex);
        if (result.unavailable.empty()) result.unavailable = e.what();
        halt = true;
      } catch (const IoError& e) {
        fail(item, e.what(), true);
      } catch (const InputError& e) {
        fail(item, e.what(), false);
      } catch (const std::bad_alloc&) {
        fail(item, item.input + ": out of memory", false);
      } catch (const std::exception& e) {
        fail(item, item.input + ": " + e.what(), false);
      }
      if (outcome == Outcome::Abandoned) break;
      {
        std::lock_guard lock(mutex);
        if (outcome == Outcome::Done) ++result.done;
        if (outcome == Outcome::Skipped) ++result.skipped;
      }
      finished.fetch_add(1);
      wake.notify_all();
    }
    std::lock_guard lock(mutex);
    result.seconds.read += s.read;
    result.seconds.decode += s.decode;
    result.seconds.table += s.table;
    result.seconds.remap += s.remap;
    result.seconds.encode += s.encode;
    result.seconds.write += s.write;
    --running;
    wake.notify_all();
  }
};

}  // namespace

BatchResult run_batch(const std::vector<BatchItem>& items, RemapTableCache& tables, const BatchOptions& options) {
  const Clock::time_point start = Clock::now();
  // Each worker is one thread: OpenCV's own parallel loops would make --jobs meaningless.
  const int cv_threads = cv::getNumThreads();
  cv::setNumThreads(1);
  Runner r(items, tables, options);
  const int n = std::max(1, std::min<int>(options.jobs, static_cast<int>(items.size())));
  std::vector<std::thread> threads;
  r.running = n;
  for (int k = 0; k < n; ++k) threads.emplace_back([&r] { r.work(); });
  {
    std::unique_lock lock(r.mutex);
    while (r.running > 0) {
      r.wake.wait_for(lock, std::chrono::milliseconds(100));
      if (options.on_progress) {
        lock.unlock();
        options.on_progress(r.finished.load(), static_cast<int>(items.size()));
        lock.lock();
      }
    }
  }
  for (auto& t : threads) t.join();
  cv::setNumThreads(cv_threads);
  BatchResult result = std::move(r.result);
  result.interrupted = options.stop && options.stop->load();
  result.not_started = static_cast<int>(items.size()) - result.done - result.skipped -
                       static_cast<int>(result.failures.size());
  result.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (options.on_progress) options.on_progress(r.finished.load(), static_cast<int>(items.size()));
  return result;
}

}  // namespace radmatch::imaging
