// `serve` run in this process: the HTTP server until SIGINT or SIGTERM. Linked into the
// `funnelras-serve` program and the tests, not into `funnelras` (serve_program.h).

#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <ctime>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>
#include <string_view>
#include <system_error>
#include <thread>
#include <vector>

#include "app.h"
#include "exit_codes.h"
#include "serve_command.h"

namespace funnelras {
namespace cli {
namespace {

namespace fs = std::filesystem;

bool IsLoopback(const std::string& host) {
  return host == "127.0.0.1" || host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

std::string UrlHost(const std::string& host) {
  return host.find(':') != std::string::npos ? "[" + host + "]" : host;
}

}  // namespace

int RunServe(const ServeArgs& args) {
  ServerOptions options = args.options;
  options.log = args.quiet ? nullptr : &std::cerr;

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
      return kExitRunFailed;
    }
    std::cerr << "stopped\n";
    return kExitOk;
  } catch (const BindError& e) {
    std::cerr << "funnelras serve: " << e.what() << "\n";
    return kExitCannotBind;
  } catch (const std::exception& e) {
    std::cerr << "funnelras serve: " << e.what() << "\n";
    return kExitRunFailed;
  }
}

}  // namespace cli

int RunServeCommand(int argc, char** argv) {
  std::vector<const char*> args = {"funnelras", "serve"};
  const int first = argc > 1 && std::string_view(argv[1]) == "serve" ? 2 : 1;
  for (int i = first; i < argc; ++i) args.push_back(argv[i]);
  return cli::Main(static_cast<int>(args.size()), args.data(), cli::RunServe);
}

}  // namespace funnelras
