#include "serve_command.h"

#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <exception>
#include <filesystem>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <thread>

#include "funnelras/http_server.h"

#ifndef FUNNELRAS_SOURCE_DIR
#define FUNNELRAS_SOURCE_DIR "."
#endif

namespace funnelras {
namespace {

namespace fs = std::filesystem;

constexpr const char* kUsage = R"(usage: funnelras serve [flags]

Serves the engine over HTTP (API v1, see GET /api/v1/openapi.json) and the browser
front-end. Stops cleanly on SIGINT or SIGTERM.

  --host HOST            address to bind (default 127.0.0.1: this machine only)
  --port N               port (default 8080; 0 picks a free port and prints it)
  --web DIR              static front-end (default <source>/web, else ./web)
  --examples DIR         example scenarios (default <source>/examples, else ./examples)
  --threads N            worker threads, at least 2 (default: hardware concurrency)
  --max-body BYTES       largest request body; K and M suffixes are KiB, MiB (default 1M)
  --max-obstacles N      obstacles per request (default 256)
  --max-starts N         starts per request (default 16)
  --max-horizon S        horizon per request, seconds (default 120)
  --max-iterations N     params.algorithm.max_iterations per request (default 200)
  --max-restarts N       params.algorithm.restarts per request (default 50)
  --budget-ms MS         wall-clock budget per synthesis; past it the partial result is
                         returned marked stopped (default 10000)
  --read-timeout-ms MS   a client silent this long mid-request is disconnected (default 5000)
  --write-timeout-ms MS  a client that reads nothing this long is disconnected (default 5000)
  --quiet                no request log
  --help                 this text

Each request is logged to stderr as: METHOD PATH STATUS DURATION ms.
)";

// A flag's value could not be used; the message names the flag.
struct FlagError {
  std::string message;
};

std::uint64_t ParseCount(const std::string& flag, const std::string& text, std::uint64_t min,
                         std::uint64_t max) {
  std::uint64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || text.empty()) {
    throw FlagError{flag + " takes a whole number, got \"" + text + "\""};
  }
  if (value < min || value > max) {
    throw FlagError{flag + " must be in [" + std::to_string(min) + ", " + std::to_string(max) +
                    "], got " + text};
  }
  return value;
}

int ParseInt(const std::string& flag, const std::string& text, int min) {
  return static_cast<int>(ParseCount(flag, text, static_cast<std::uint64_t>(min),
                                     static_cast<std::uint64_t>(std::numeric_limits<int>::max())));
}

std::size_t ParseBytes(const std::string& flag, std::string text) {
  std::uint64_t scale = 1;
  if (!text.empty() && (text.back() == 'K' || text.back() == 'k')) {
    scale = 1024;
    text.pop_back();
  } else if (!text.empty() && (text.back() == 'M' || text.back() == 'm')) {
    scale = 1024 * 1024;
    text.pop_back();
  }
  const std::uint64_t max = (std::uint64_t{1} << 32) / scale;  // 4 GiB is beyond any scenario
  return static_cast<std::size_t>(ParseCount(flag, text, 1, max) * scale);
}

double ParsePositive(const std::string& flag, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno != 0 || !std::isfinite(value) ||
      !(value > 0.0)) {
    throw FlagError{flag + " takes a positive number, got \"" + text + "\""};
  }
  return value;
}

// The source tree's directory when this binary runs from a build of it, else the working
// directory's.
fs::path DefaultDir(const char* name) {
  std::error_code ec;
  const fs::path in_source = fs::path(FUNNELRAS_SOURCE_DIR) / name;
  if (fs::is_directory(in_source, ec)) return in_source;
  return fs::path(name);
}

bool IsLoopback(const std::string& host) {
  return host == "127.0.0.1" || host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

std::string UrlHost(const std::string& host) {
  return host.find(':') != std::string::npos ? "[" + host + "]" : host;
}

struct Flags {
  ServerOptions options;
  bool help = false;
  bool quiet = false;
};

Flags ParseFlags(int argc, char** argv) {
  Flags flags;
  flags.options.web_dir = DefaultDir("web");
  flags.options.examples_dir = DefaultDir("examples");
  ServerOptions& o = flags.options;
  ServerLimits& limits = o.limits;

  int first = 1;
  if (argc > 1 && std::string_view(argv[1]) == "serve") first = 2;
  for (int i = first; i < argc; ++i) {
    std::string flag = argv[i];
    std::optional<std::string> inline_value;
    if (const auto equals = flag.find('=');
        flag.rfind("--", 0) == 0 && equals != std::string::npos) {
      inline_value = flag.substr(equals + 1);
      flag.resize(equals);
    }
    const auto value = [&]() -> std::string {
      if (inline_value) return *inline_value;
      if (i + 1 >= argc) throw FlagError{flag + " needs a value"};
      return argv[++i];
    };
    if (flag == "--help" || flag == "-h") {
      flags.help = true;
    } else if (flag == "--quiet") {
      flags.quiet = true;
    } else if (flag == "--host") {
      o.host = value();
      if (o.host.empty()) throw FlagError{"--host needs a non-empty address"};
    } else if (flag == "--port") {
      o.port = ParseInt(flag, value(), 0);
      if (o.port > 65535) throw FlagError{"--port must be in [0, 65535]"};
    } else if (flag == "--web") {
      o.web_dir = value();
    } else if (flag == "--examples") {
      o.examples_dir = value();
    } else if (flag == "--threads") {
      // One thread would let a single slow synthesis block every other request.
      o.threads = ParseInt(flag, value(), 2);
    } else if (flag == "--max-body") {
      limits.max_body_bytes = ParseBytes(flag, value());
    } else if (flag == "--max-obstacles") {
      limits.max_obstacles = static_cast<std::size_t>(ParseInt(flag, value(), 1));
    } else if (flag == "--max-starts") {
      limits.max_starts = static_cast<std::size_t>(ParseInt(flag, value(), 1));
    } else if (flag == "--max-horizon") {
      limits.max_horizon = ParsePositive(flag, value());
    } else if (flag == "--max-iterations") {
      limits.max_iterations = ParseInt(flag, value(), 1);
    } else if (flag == "--max-restarts") {
      limits.max_restarts = ParseInt(flag, value(), 0);
    } else if (flag == "--budget-ms") {
      limits.budget = std::chrono::milliseconds(ParseInt(flag, value(), 1));
    } else if (flag == "--read-timeout-ms") {
      o.read_timeout = std::chrono::milliseconds(ParseInt(flag, value(), 1));
    } else if (flag == "--write-timeout-ms") {
      o.write_timeout = std::chrono::milliseconds(ParseInt(flag, value(), 1));
    } else {
      throw FlagError{"unknown flag \"" + flag + "\""};
    }
  }
  return flags;
}

}  // namespace

int RunServeCommand(int argc, char** argv) {
  Flags flags;
  try {
    flags = ParseFlags(argc, argv);
  } catch (const FlagError& e) {
    std::cerr << "funnelras serve: " << e.message << "\n(see funnelras serve --help)\n";
    return 2;
  }
  if (flags.help) {
    std::cout << kUsage;
    return 0;
  }
  ServerOptions& options = flags.options;
  options.log = flags.quiet ? nullptr : &std::cerr;

  // SIGINT and SIGTERM are taken synchronously by one thread of ours: blocked here, before
  // any worker exists, so every thread the server starts inherits the mask and none is
  // interrupted mid-request. A shell starts background jobs with SIGINT ignored, and an
  // ignored signal is discarded rather than left pending for sigtimedwait; a handler (never
  // run: the signals stay blocked) makes both stop the server however it was started.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  struct sigaction action {};
  action.sa_handler = [](int) {};
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);

  try {
    HttpServer server(options);
    const int port = server.Bind();
    std::error_code ec;
    if (!fs::is_regular_file(options.web_dir / "index.html", ec)) {
      std::cerr << "note: no front-end at " << options.web_dir.string()
                << "/index.html; serving the API only (--web DIR)\n";
    }
    if (!fs::is_directory(options.examples_dir, ec)) {
      std::cerr << "note: no examples directory " << options.examples_dir.string()
                << " (--examples DIR)\n";
    }
    if (!IsLoopback(options.host)) {
      std::cerr << "warning: listening on " << options.host
                << " makes the engine reachable from other machines\n";
    }
    std::cerr << "listening on http://" << UrlHost(options.host) << ":" << port << std::endl;

    std::atomic<bool> done{false};
    std::thread waiter([&] {
      const timespec poll{0, 200 * 1000 * 1000};
      while (!done.load()) {
        const int caught = sigtimedwait(&signals, nullptr, &poll);
        if (caught == SIGINT || caught == SIGTERM) {
          std::cerr << "stopping (" << (caught == SIGINT ? "SIGINT" : "SIGTERM") << ")\n";
          server.Stop();
          return;
        }
      }
    });
    const bool served = server.Listen();
    done.store(true);
    waiter.join();
    server.Stop();
    if (!served) {
      std::cerr << "funnelras serve: the server stopped with an error\n";
      return 1;
    }
    std::cerr << "stopped\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "funnelras serve: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace funnelras
