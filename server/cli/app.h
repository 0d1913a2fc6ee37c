#pragma once
// The command line of `funnelras`: one CLI11 parser with the subcommands synthesize, serve and
// snapshot, --help and --version. Parsing is apart from running, so the tests drive both in
// process.

namespace funnelras::cli {

struct ServeArgs;

/// Runs the parsed `serve` subcommand in this process (serve_command.h's RunServe).
using ServeRunner = int (*)(const ServeArgs& args);

/// Parses `argv` (argv[0] the program) and runs the subcommand it names. No exception leaves:
/// a failure is a message on standard error and an exit status (exit_codes.h). Bad flags and
/// unknown words are 2 with a message naming them; --help and --version are 0; no
/// subcommand prints the usage to standard error, 2.
///
/// `serve` runs in process through `run_serve` when one is given (the `funnelras-serve`
/// program and the tests). Without one, its flags are checked here and the process becomes
/// `funnelras-serve` (serve_program.h), so that `funnelras synthesize` never loads the HTTP
/// server's libraries.
int Main(int argc, const char* const* argv, ServeRunner run_serve = nullptr);

}  // namespace funnelras::cli
