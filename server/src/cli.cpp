#include "cli.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <string>
#include <system_error>

#include "funnelras/codec.h"
#include "funnelras/error.h"

namespace funnelras::cli {
namespace {

// Three significant digits: enough to read a summary, short enough for one line. Large
// values (input peaks of thousands) read better whole than as 7.5e+03.
std::string Short(double value) {
  char buffer[32];
  if (std::fabs(value) >= 1000.0 && std::fabs(value) < 1e9) {
    std::snprintf(buffer, sizeof buffer, "%.0f", value);
  } else {
    std::snprintf(buffer, sizeof buffer, "%.3g", value);
  }
  return buffer;
}

std::optional<std::string> ReadAll(const std::string& path, std::string* error) {
  if (path == "-") {
    std::ostringstream text;
    text << std::cin.rdbuf();
    return text.str();
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = "cannot open " + path + ": " + std::generic_category().message(errno);
    return std::nullopt;
  }
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) {
    *error = "cannot read " + path;
    return std::nullopt;
  }
  return text;
}

void PrintErrors(std::ostream& err, const std::string& source,
                 const std::vector<FieldError>& errors) {
  for (const auto& error : errors) {
    // An empty pointer is the whole document (e.g. a JSON syntax error).
    err << source << ": ";
    if (!error.pointer.empty()) err << error.pointer << ": ";
    err << error.message << "\n";
  }
}

}  // namespace

std::optional<SynthesizeArgs> ParseSynthesizeArgs(const std::vector<std::string>& args,
                                                  std::string* error) {
  SynthesizeArgs parsed;
  bool have_path = false;
  for (std::size_t k = 0; k < args.size(); ++k) {
    const std::string& arg = args[k];
    auto value = [&](const char* option) -> const std::string* {
      if (k + 1 >= args.size()) {
        *error = std::string(option) + " needs a value";
        return nullptr;
      }
      return &args[++k];
    };
    if (arg == "-o" || arg == "--output") {
      const std::string* path = value("-o");
      if (path == nullptr) return std::nullopt;
      parsed.output_path = *path;
    } else if (arg == "--max-samples") {
      const std::string* text = value("--max-samples");
      if (text == nullptr) return std::nullopt;
      std::size_t n = 0;
      const auto [end, code] = std::from_chars(text->data(), text->data() + text->size(), n);
      if (code != std::errc() || end != text->data() + text->size() || n < 3) {
        *error = "--max-samples needs a whole number of at least 3, got \"" + *text + "\"";
        return std::nullopt;
      }
      parsed.max_samples = n;
    } else if (arg == "-q" || arg == "--quiet") {
      parsed.quiet = true;
    } else if (arg.size() > 1 && arg[0] == '-') {
      *error = "unknown option " + arg;
      return std::nullopt;
    } else if (have_path) {
      *error = "one scenario file only (got " + parsed.scenario_path + " and " + arg + ")";
      return std::nullopt;
    } else {
      parsed.scenario_path = arg;
      have_path = true;
    }
  }
  if (!have_path) {
    *error = "missing the scenario file";
    return std::nullopt;
  }
  return parsed;
}

std::string RunSummary(std::size_t index, const RunResult& run) {
  std::string line = "run " + std::to_string(index) + ": ";
  switch (run.status) {
    case RunStatus::kSuccess: {
      line += "success in " + std::to_string(run.iterations) +
              (run.iterations == 1 ? " iteration" : " iterations");
      if (run.metrics.reach_time) line += ", reach " + Short(*run.metrics.reach_time) + " s";
      if (run.metrics.min_clearance) line += ", clearance " + Short(*run.metrics.min_clearance);
      line += ", max |u| " + Short(run.metrics.max_abs_input);
      break;
    }
    case RunStatus::kFailed:
      line += "failed: " + run.reason;
      break;
    case RunStatus::kRejected:
      line += "rejected: " + (run.pointer.empty() ? "" : run.pointer + ": ") + run.reason;
      break;
  }
  if (run.stopped) line += " (stopped early)";
  return line;
}

int RunSynthesize(const SynthesizeArgs& args, std::ostream& out, std::ostream& err) {
  const std::string& source = args.scenario_path == "-" ? "<stdin>" : args.scenario_path;
  std::string error;
  auto text = ReadAll(args.scenario_path, &error);
  if (!text) {
    err << "funnelras: " << error << "\n";
    return kExitUsage;
  }
  Scenario scenario;
  SynthesisResult result;
  try {
    scenario = codec::ScenarioFromJson(codec::ParseJson(*text));
    result = Synthesize(scenario);
  } catch (const ScenarioError& e) {
    PrintErrors(err, source, e.errors());
    return kExitUsage;
  }

  codec::ResultJsonOptions options;
  options.max_samples = args.max_samples;
  // Strings from the engine are meant to be UTF-8; replace rather than throw if one is not.
  const std::string body = codec::ResultToJson(scenario, result, options)
                               .dump(2, ' ', false, nlohmann::json::error_handler_t::replace) +
                           "\n";
  if (args.output_path) {
    std::ofstream file(*args.output_path, std::ios::binary | std::ios::trunc);
    if (!file) {
      err << "funnelras: cannot write " << *args.output_path << ": "
          << std::generic_category().message(errno) << "\n";
      return kExitUsage;
    }
    file << body;
    file.close();
    if (!file) {
      err << "funnelras: cannot write " << *args.output_path << "\n";
      return kExitUsage;
    }
  } else {
    out << body;
    out.flush();
  }

  bool all_succeeded = true;
  for (std::size_t k = 0; k < result.runs.size(); ++k) {
    const RunResult& run = result.runs[k];
    if (run.status != RunStatus::kSuccess) all_succeeded = false;
    if (!args.quiet) err << RunSummary(k, run) << "\n";
  }
  if (!args.quiet) {
    for (const auto& warning : result.warnings) err << "warning: " << warning << "\n";
  }
  return all_succeeded ? kExitOk : kExitRunFailed;
}

int RunSynthesizeCommand(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  for (const auto& arg : args) {
    if (arg == "-h" || arg == "--help") {
      PrintUsage(std::cout);
      return kExitOk;
    }
  }
  std::string error;
  auto parsed = ParseSynthesizeArgs(args, &error);
  if (!parsed) {
    std::cerr << "funnelras synthesize: " << error << "\n";
    PrintUsage(std::cerr);
    return kExitUsage;
  }
  return RunSynthesize(*parsed, std::cout, std::cerr);
}

int RunSnapshotCommand(int /*argc*/, char** /*argv*/) {
  std::cerr << "funnelras snapshot: not built: the renderer is not part of this build\n";
  return kExitNotBuilt;
}

void PrintUsage(std::ostream& out) {
  out << "usage:\n"
         "  funnelras synthesize SCENARIO.json [-o RESULT.json] [--max-samples N] [--quiet]\n"
         "      run Algorithm 1 for every start; the result (funnel-ras-result/1) goes to\n"
         "      RESULT.json or standard output, a summary per run to standard error.\n"
         "      SCENARIO.json may be - for standard input. Exit status: 0 every run\n"
         "      succeeded, 1 some run failed or was rejected, 2 unusable input.\n"
         "  funnelras serve [options]      the HTTP API and the browser studio\n"
         "                                 (funnelras serve --help)\n"
         "  funnelras snapshot ...         render the funnel tube to PNG (not in this build)\n"
         "  funnelras --help | --version\n";
}

}  // namespace funnelras::cli
