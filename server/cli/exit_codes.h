#pragma once
// The exit statuses of `funnelras`, shared by every subcommand (README.md, "Command line").

namespace funnelras::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;  // synthesize: a run failed or was rejected;
                                          // serve: the server could not start or failed
inline constexpr int kExitUsage = 2;      // bad arguments, unreadable or invalid scenario
inline constexpr int kExitNotBuilt = 3;   // the subcommand is not part of this build;
inline constexpr int kExitCannotBind = 3;  // serve: the port is taken or not ours to bind
inline constexpr int kExitRenderFailed = 4;  // snapshot: no GL context here, or drawing failed

}  // namespace funnelras::cli
