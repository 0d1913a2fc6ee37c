#include "map_command.h"

#include <algorithm>
#include <atomic>
#include <iostream>
#include <limits>
#include <ostream>
#include <thread>

#include "exit_codes.h"
#include "input.h"
#include "funnelras/map_json.h"
#include "funnelras/map_sweep.h"
#include "interrupt.h"
#include "shard.h"
#include "output.h"
#include "progress.h"
#include "validators.h"

namespace funnelras::cli {

using sweep::MapGrid;
using sweep::MakeGrid;
using sweep::SweepOptions;
using sweep::MapCell;
using sweep::Sweep;
using sweep::MapJson;
using sweep::CellToJson;
using sweep::WriteMapJson;
using sweep::MapHeader;

namespace {

CLI::Validator ComponentPair() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const auto pair = ParsePair(text, ',');
        if (!pair || pair->first == pair->second) {
          return "takes two different component indices \"i,j\" (from 0), got \"" + text + "\"";
        }
        return "";
      },
      "");
}

}  // namespace

CLI::App& AddMapCommand(CLI::App& app, MapArgs* args) {
  CLI::App& command = *app.add_subcommand(
      "map", "Run Algorithm 1 from every cell centre of a grid: where the method works.");
  command.add_option("SCENARIO", args->scenario_path,
                     "the scenario (funnel-ras/1); - reads standard input")
      ->type_name("FILE")
      ->required();
  command.add_option("--grid", args->grid, "N: an N x N grid of cells")
      ->type_name("N")
      ->check(WholeNumber(1, 2000))
      ->required();
  command
      .add_option("--components", args->components,
                  "the two constrained components the grid spans, from 0 (the others come from "
                  "the scenario's first start)")
      ->type_name("i,j")
      ->check(ComponentPair())
      ->capture_default_str();
  command
      .add_option("--threads", args->threads, "worker threads (default: every core)")
      ->type_name("T")
      ->check(WholeNumber(1, 1024));
  command
      .add_option("--shard", args->shard,
                  "compute only the cells c with c mod N == K (K from 0); merge joins the shards")
      ->type_name("K/N")
      ->check(ShardSpec())
      ->capture_default_str();
  command
      .add_option("--cell-budget-ms", args->cell_budget_ms,
                  "stop any one cell's synthesis after N ms (the cell is then stopped)")
      ->type_name("N")
      ->check(WholeNumber(1, std::numeric_limits<int>::max()))
      ->capture_default_str();
  command.add_option("-o,--output", args->output_path, "write the map here")
      ->type_name("MAP.json");
  command.add_flag("-q,--quiet", args->quiet, "no progress on standard error");
  command.footer(
      "The map (funnel-ras-map/1) goes to MAP.json or standard output. Cells are row-major,\n"
      "the column along the first component. It is the same whatever --threads, but for cells\n"
      "that --cell-budget-ms stops (status stopped: they depend on the machine). Ctrl-C keeps\n"
      "the cells done and writes the rest not_attempted.\n"
      "Exit status: 0 every cell attempted, 1 interrupted, 2 unusable input.\n");
  return command;
}

int RunMap(const MapArgs& args, std::ostream& out, std::ostream& err) {
  const std::optional<Problem> read = ReadProblem(args.scenario_path, err);
  if (!read) return kExitUsage;
  const Problem& problem = *read;
  if (problem.scenario().starts.empty()) {
    err << "funnelras map: " << SourceName(args.scenario_path)
        << ": /starts: needs a start (the components off the grid come from the first)\n";
    return kExitUsage;
  }
  const auto [first, second] = *ParsePair(args.components, ',');
  const int constrained = problem.model().constrained_size();
  if (first >= constrained || second >= constrained) {
    err << "funnelras map: --components: the model has " << constrained
        << " constrained components (0 to " << constrained - 1 << "), got \"" << args.components
        << "\"\n";
    return kExitUsage;
  }
  const MapGrid grid = MakeGrid(problem, args.grid, first, second);

  const InterruptGuard guard;
  SweepOptions options;
  options.cell_budget = std::chrono::milliseconds(args.cell_budget_ms);
  options.threads = args.threads > 0 ? static_cast<unsigned>(args.threads)
                                     : std::max(1u, std::thread::hardware_concurrency());
  options.shard = *ParseShard(args.shard);
  options.cancel = &InterruptGuard::interrupted();
  Progress progress(err, "map", StandardErrorIsTerminal() && &err == &std::cerr);
  if (!args.quiet) {
    options.on_progress = [&progress](std::size_t done, std::size_t total) {
      progress.Update(done, total);
    };
  }
  const std::vector<MapCell> cells = Sweep(problem, grid, options);
  progress.Finish();

  std::vector<MapJson> json;
  json.reserve(cells.size());
  bool complete = true;
  for (const MapCell& cell : cells) {
    json.push_back(CellToJson(cell));
    if (cell.status == RunStatus::kNotAttempted) complete = false;
  }
  if (!WriteOutput(args.output_path, WriteMapJson(MapHeader(problem, grid, options), json), out,
                   err)) {
    return kExitUsage;
  }
  if (!complete) {
    err << "funnelras map: interrupted; the cells not done are not_attempted\n";
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace funnelras::cli
