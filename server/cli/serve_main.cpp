// funnelras-serve: the HTTP server program that `funnelras serve` becomes (serve_program.h).

#include "serve_command.h"

int main(int argc, char** argv) { return funnelras::RunServeCommand(argc, argv); }
