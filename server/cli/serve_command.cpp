#include "serve_command.h"

#include <chrono>
#include <filesystem>
#include <limits>
#include <string>
#include <system_error>

#include "app.h"
#include "exit_codes.h"
#include "validators.h"

#ifndef FUNNELRAS_SOURCE_DIR
#define FUNNELRAS_SOURCE_DIR "."
#endif

namespace funnelras {
namespace cli {
namespace {

namespace fs = std::filesystem;

constexpr int kMaxInt = std::numeric_limits<int>::max();

// The source tree's directory when this binary runs from a build of it, else the working
// directory's.
fs::path DefaultDir(const char* name) {
  std::error_code ec;
  const fs::path in_source = fs::path(FUNNELRAS_SOURCE_DIR) / name;
  if (fs::is_directory(in_source, ec)) return in_source;
  return fs::path(name);
}

fs::path DefaultFile(const char* name) {
  std::error_code ec;
  const fs::path in_source = fs::path(FUNNELRAS_SOURCE_DIR) / name;
  if (fs::is_regular_file(in_source, ec)) return in_source;
  return fs::path(name);
}

// A flag in milliseconds, from 1 ms.
void AddMilliseconds(CLI::App& command, const char* flag, std::chrono::milliseconds* value,
                     const char* what) {
  command
      .add_option_function<int>(
          flag, [value](int ms) { *value = std::chrono::milliseconds(ms); }, what)
      ->type_name("MS")
      ->check(WholeNumber(1, kMaxInt))
      ->default_str(std::to_string(value->count()));
}

}  // namespace

CLI::App& AddServeCommand(CLI::App& app, ServeArgs* args) {
  CLI::App& command = *app.add_subcommand(
      "serve",
      "Serve the HTTP API and the browser studio.");
  ServerOptions& o = args->options;
  ServerLimits& limits = o.limits;
  o.web_dir = DefaultDir("web");
  o.examples_dir = DefaultDir("examples");
  o.readme_path = DefaultFile("README.md");
  command.add_option("--host", o.host, "address to bind (127.0.0.1: this machine only)")
      ->type_name("HOST")
      ->check(CLI::Validator(
          [](std::string& host) { return host.empty() ? std::string("needs an address") : ""; },
          ""))
      ->capture_default_str();
  command.add_option("--port", o.port, "port, 0 to 65535; 0 picks a free port and prints it")
      ->type_name("N")
      ->check(WholeNumber(0, 65535))
      ->capture_default_str();
  command.add_option("--web", o.web_dir, "static front-end (default: <source>/web, else ./web)")
      ->type_name("DIR")
      ->capture_default_str();
  command.add_option("--examples", o.examples_dir, "example scenarios (default: <source>/examples, else ./examples)")
      ->type_name("DIR")
      ->capture_default_str();
  command.add_option("--readme", o.readme_path,
                     "the README, served to the studio's help page (default: <source>/README.md, "
                     "else ./README.md)")
      ->type_name("FILE")
      ->capture_default_str();
  command.add_option("--max-body", limits.max_body_bytes, "largest request body; K and M are KiB, MiB")
      ->type_name("BYTES")
      ->transform(CLI::Validator(CLI::AsSizeValue(false)).description(""))
      ->check(WholeNumber(1, std::int64_t{1} << 32))
      ->default_str("1M");
  command.add_option("--max-obstacles", limits.max_obstacles, "obstacles per request")
      ->type_name("N")
      ->check(WholeNumber(1, kMaxInt))
      ->capture_default_str();
  command.add_option("--max-starts", limits.max_starts, "starts per request")
      ->type_name("N")
      ->check(WholeNumber(1, kMaxInt))
      ->capture_default_str();
  command.add_option("--max-horizon", limits.max_horizon, "horizon per request, seconds")
      ->type_name("S")
      ->check(PositiveNumber())
      ->capture_default_str();
  command.add_option("--max-iterations", limits.max_iterations,
                     "params.algorithm.max_iterations per request")
      ->type_name("N")
      ->check(WholeNumber(1, kMaxInt))
      ->capture_default_str();
  command.add_option("--max-restarts", limits.max_restarts,
                     "params.algorithm.restarts per request")
      ->type_name("N")
      ->check(WholeNumber(0, kMaxInt))
      ->capture_default_str();
  AddMilliseconds(command, "--budget-ms", &limits.budget,
                  "wall-clock budget per request, encoding and drawing included; past it the "
                  "partial result is returned marked stopped");
  command.add_option("--max-response-numbers", limits.max_response_numbers,
                     "numbers in one answer's trajectories and funnels; past it the runs are "
                     "thinned to fewer samples (at least 3) and the answer says so")
      ->type_name("N")
      ->check(WholeNumber(1, std::numeric_limits<std::int64_t>::max()))
      ->capture_default_str();
  command.add_option("--threads", o.threads, "syntheses and renders at once, at least 2 (default: the cores)")
      ->type_name("N")
      ->check(WholeNumber(2, kMaxInt));
  AddMilliseconds(command, "--queue-wait-ms", &o.queue_wait,
                  "a synthesis or render waits this long for a free slot, then gets 503");
  command.add_option("--io-threads", o.io_threads,
                     "connections served at once; past them the idlest is closed")
      ->type_name("N")
      ->check(WholeNumber(2, 100000))
      ->capture_default_str();
  AddMilliseconds(command, "--request-timeout-ms", &o.request_timeout,
                  "a request's head and body must arrive, and its answer be taken, within this");
  AddMilliseconds(command, "--grace-ms", &o.grace,
                  "on SIGINT or SIGTERM, requests in hand get this long before every "
                  "connection is closed");
  command.add_option("--allow-host", o.allowed_hosts,
                     "a Host name to answer besides localhost, IP addresses and --host "
                     "(repeatable); others get 421")
      ->type_name("NAME");
  AddMilliseconds(command, "--read-timeout-ms", &o.read_timeout,
                  "a client silent this long mid-request is disconnected");
  AddMilliseconds(command, "--write-timeout-ms", &o.write_timeout,
                  "a client that reads nothing this long is disconnected");
  command.add_flag("--gzip-loopback", o.gzip_loopback,
                   "gzip answers for clients on this machine too (a proxy here that does not "
                   "compress); by default only clients elsewhere that accept gzip get it");
  command.add_flag("--quiet", args->quiet, "no request log");
  command.footer(
      "API v1 is described by GET /api/v1/openapi.json. Stops cleanly on SIGINT or SIGTERM.\n"
      "Each request is logged to stderr as: METHOD PATH STATUS DURATION ms.\n"
      "Exit status: 0 after a clean stop, 1 the server cannot start, 2 bad flags, 3 the port is\n"
      "taken (or not this user's to bind).\n");
  return command;
}

}  // namespace cli
}  // namespace funnelras
