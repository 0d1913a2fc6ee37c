#pragma once
// `funnelras serve`: the HTTP server from the command line.

namespace funnelras {

/// Runs `funnelras serve [flags]` until SIGINT or SIGTERM. argv[0] is the subcommand's name;
/// the flags follow (a leading "serve" after the program name is skipped as well, so both
/// `RunServeCommand(argc - 1, argv + 1)` and `RunServeCommand(argc, argv)` work).
/// Returns the process exit code: 0 after a clean stop or --help, 2 for bad flags, 1 when the
/// server cannot start.
int RunServeCommand(int argc, char** argv);

}  // namespace funnelras
