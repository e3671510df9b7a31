// Shared pieces of the subcommands: option parsing helpers and exit codes.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace radmatch::cli {

enum ExitCode { kOk = 0, kNoModel = 1, kBadInput = 2, kIoFailure = 3 };

// Each subcommand registers itself and sets `run` to the action to take when it is chosen.
using Action = std::function<int()>;
void add_synth_command(CLI::App& app, Action& run);

// "WxH" → (W, H); throws CLI::ValidationError-compatible messages via the validator below.
bool parse_size(const std::string& text, int& width, int& height);
CLI::Validator size_validator();

}  // namespace radmatch::cli
