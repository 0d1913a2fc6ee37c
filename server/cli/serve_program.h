#pragma once
// The HTTP server is a program of its own, `funnelras-serve`, installed beside `funnelras`:
// it alone links cpp-httplib and OpenSSL, whose loading and initialisation (OpenSSL reads its
// configuration file) cost a command such as `funnelras synthesize` about 2.5 ms before it has
// read its first byte.
// `funnelras serve FLAGS` checks the flags and then becomes that program.

namespace funnelras::cli {

/// The name of the server program, looked up in the directory of the running executable.
inline constexpr const char* kServeProgram = "funnelras-serve";

/// Replaces this process with `funnelras-serve` and the same words (argv[1] on, `serve`
/// first), so its process id, signals and standard streams stay the caller's. Returns only
/// when that fails: a message naming the program and the reason on standard error, and
/// kExitRunFailed.
int BecomeServeProgram(int argc, const char* const* argv);

}  // namespace funnelras::cli
