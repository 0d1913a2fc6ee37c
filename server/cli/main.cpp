// funnelras: synthesize | serve | snapshot. No exception leaves main: a failure is a message
// and an exit status, never an abort.

#include <exception>
#include <iostream>
#include <string>

#include "cli.h"
#include "funnelras/version.h"
#include "serve_command.h"

int main(int argc, char** argv) {
  namespace cli = funnelras::cli;
  try {
    if (argc < 2) {
      cli::PrintUsage(std::cerr);
      return cli::kExitUsage;
    }
    const std::string command = argv[1];
    // Each subcommand sees its own name as argv[0].
    if (command == "synthesize") return cli::RunSynthesizeCommand(argc - 1, argv + 1);
    if (command == "serve") return funnelras::RunServeCommand(argc - 1, argv + 1);
    if (command == "snapshot") return cli::RunSnapshotCommand(argc - 1, argv + 1);
    if (command == "--help" || command == "-h" || command == "help") {
      cli::PrintUsage(std::cout);
      return cli::kExitOk;
    }
    if (command == "--version") {
      std::cout << "funnelras " << funnelras::kVersion << "\n";
      return cli::kExitOk;
    }
    std::cerr << "funnelras: unknown command \"" << command << "\"\n";
    cli::PrintUsage(std::cerr);
    return cli::kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "funnelras: " << e.what() << "\n";
    return cli::kExitUsage;
  } catch (...) {
    std::cerr << "funnelras: unexpected error\n";
    return cli::kExitUsage;
  }
}
