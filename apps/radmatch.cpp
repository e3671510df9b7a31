// radmatch: the command-line front end. Parses arguments, calls the library, prints.
#include <iostream>
#include <string>
#include <stdexcept>

#include "cli_common.h"
#include "io/errors.h"

namespace {

// The flag that sets a library option (io/errors.h's OptionError names options as the library
// does: words joined by '_').
std::string flag_of(const CLI::App& app, const std::string& option) {
  const auto subs = app.get_subcommands();
  const std::string command = subs.empty() ? "" : subs.front()->get_name();
  if ((option == "f_threshold" || option == "h_threshold") && command != "rank") return "--threshold";
  std::string flag = "--" + option;
  for (char& c : flag)
    if (c == '_') c = '-';
  return flag;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace radmatch::cli;
  CLI::App app{"radmatch: match image pairs through radial lens distortion, and undo it"};
  app.set_version_flag("--version", RADMATCH_VERSION);
  app.require_subcommand(1);
  Action run_synth, run_estimate, run_undistort, run_distort, run_pair, run_rank, run_features, run_calibrate;
  add_synth_command(app, run_synth);
  add_estimate_command(app, run_estimate);
  add_undistort_command(app, run_undistort);
  add_distort_command(app, run_distort);
  add_pair_command(app, run_pair);
  add_rank_command(app, run_rank);
  add_features_command(app, run_features);
  add_calibrate_command(app, run_calibrate);

  // A first word that is neither an option nor a command: name it (CLI11 would only say that a
  // subcommand is required).
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    for (const auto* sub : app.get_subcommands({})) known = known || sub->get_name() == argv[1];
    if (!known) {
      std::cerr << "radmatch: unknown command '" << argv[1]
                << "' (commands: estimate, pair, rank, calibrate, features, undistort, distort, synth; see radmatch --help)\n";
      return kBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "radmatch: " << e.what() << " (see radmatch --help)\n";
    return kBadInput;
  }

  try {
    for (auto* sub : app.get_subcommands()) {
      if (sub->get_name() == "synth") return run_synth();
      if (sub->get_name() == "estimate") return run_estimate();
      if (sub->get_name() == "undistort") return run_undistort();
      if (sub->get_name() == "distort") return run_distort();
      if (sub->get_name() == "pair") return run_pair();
      if (sub->get_name() == "rank") return run_rank();
      if (sub->get_name() == "features") return run_features();
      if (sub->get_name() == "calibrate") return run_calibrate();
    }
    return kBadInput;
  } catch (const radmatch::OptionError& e) {
    std::cerr << "radmatch: " << flag_of(app, e.option) << ": " << e.what() << "\n";
    return kBadInput;
  } catch (const radmatch::InputError& e) {
    std::cerr << "radmatch: " << e.what() << "\n";
    return kBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "radmatch: " << e.what() << "\n";
    return kBadInput;
  } catch (const radmatch::IoError& e) {
    std::cerr << "radmatch: " << e.what() << "\n";
    return kIoFailure;
  } catch (const std::exception& e) {
    std::cerr << "radmatch: internal error: " << e.what() << "\n";
    return kIoFailure;
  }
}
