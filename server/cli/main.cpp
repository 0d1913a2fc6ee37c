// funnelras: synthesize | serve | snapshot (app.h).

#include "app.h"

int main(int argc, char** argv) { return funnelras::cli::Main(argc, argv); }
