#pragma once
// `funnelras serve [flags]`: the HTTP server from the command line.

#include <CLI/CLI.hpp>

#include "funnelras/http_server.h"

namespace funnelras {
namespace cli {

struct ServeArgs {
  ServerOptions options;  // web and examples default to the source tree's, else ./web, ./examples
  bool quiet = false;     // no request log
};

/// Declares the subcommand and its flags on `app`; parsing fills `*args`.
CLI::App& AddServeCommand(CLI::App& app, ServeArgs* args);

/// Serves until SIGINT or SIGTERM, in this process (serve_run.cpp: linked into the
/// `funnelras-serve` program and the tests, not into `funnelras`). Exit status: 0 after a clean stop, 1 when the server
/// cannot start or fails.
int RunServe(const ServeArgs& args);

}  // namespace cli

/// Runs `funnelras serve [flags]` as the executable would: argv[0] is the subcommand's name
/// or the program's (a leading "serve" after the program name is skipped as well, so both
/// `RunServeCommand(argc - 1, argv + 1)` and `RunServeCommand(argc, argv)` work).
/// Returns the exit status: 0 after a clean stop or --help, 2 for bad flags, 1 when the
/// server cannot start.
int RunServeCommand(int argc, char** argv);

}  // namespace funnelras
