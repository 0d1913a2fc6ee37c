#include "cli.h"

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstdlib>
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
#ifdef FUNNELRAS_HAVE_RENDER
#include "funnelras/snapshot.h"
#endif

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

/// The arguments both subcommands share: --quiet and the one scenario file. False (with
/// `error` set) for an unknown option or a second file.
bool CommonArg(const std::string& arg, std::string* scenario_path, bool* have_path, bool* quiet,
               std::string* error) {
  if (arg == "-q" || arg == "--quiet") {
    *quiet = true;
  } else if (arg.size() > 1 && arg[0] == '-') {
    *error = "unknown option " + arg;
    return false;
  } else if (*have_path) {
    *error = "one scenario file only (got " + *scenario_path + " and " + arg + ")";
    return false;
  } else {
    *scenario_path = arg;
    *have_path = true;
  }
  return true;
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
    } else if (!CommonArg(arg, &parsed.scenario_path, &have_path, &parsed.quiet, error)) {
      return std::nullopt;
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
    case RunStatus::kStopped:
      line += "failed: " + run.reason;
      break;
    case RunStatus::kRejected:
      line += "rejected: " + (run.pointer.empty() ? "" : run.pointer + ": ") + run.reason;
      break;
  }
  if (run.status == RunStatus::kStopped) line += " (stopped early)";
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

namespace {

/// --help, then parse, then run: the shape every subcommand shares.
template <class Parse, class Run>
int RunCommand(const char* name, int argc, char** argv, Parse parse, Run run) {
  std::vector<std::string> args(argv + 1, argv + argc);
  for (const auto& arg : args) {
    if (arg == "-h" || arg == "--help") {
      PrintUsage(std::cout);
      return kExitOk;
    }
  }
  std::string error;
  auto parsed = parse(args, &error);
  if (!parsed) {
    std::cerr << "funnelras " << name << ": " << error << "\n";
    PrintUsage(std::cerr);
    return kExitUsage;
  }
  return run(*parsed, std::cout, std::cerr);
}

}  // namespace

int RunSynthesizeCommand(int argc, char** argv) {
  return RunCommand("synthesize", argc, argv, ParseSynthesizeArgs, RunSynthesize);
}

#ifdef FUNNELRAS_HAVE_RENDER

namespace {

std::optional<int> WholeArg(const std::string& text) {
  int n = 0;
  const auto [end, code] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (code != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return n;
}

std::optional<double> NumberArg(const std::string& text) {
  // strtod reports overflow ("1e400") as ERANGE.
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

// The option a CheckOptions pointer concerns, for messages.
std::string FlagFor(const std::string& pointer) {
  const std::string name = pointer.substr(1, pointer.find('/', 1) - 1);
  return "--" + name;
}

}  // namespace

std::optional<SnapshotArgs> ParseSnapshotArgs(const std::vector<std::string>& args,
                                              std::string* error) {
  SnapshotArgs parsed;
  bool have_path = false, have_output = false;
  for (std::size_t k = 0; k < args.size(); ++k) {
    const std::string& arg = args[k];
    auto value = [&](const char* option) -> const std::string* {
      if (k + 1 >= args.size()) {
        *error = std::string(option) + " needs a value";
        return nullptr;
      }
      return &args[++k];
    };
    auto whole = [&](const char* option, int* out) {
      const std::string* text = value(option);
      if (text == nullptr) return false;
      const auto n = WholeArg(*text);
      if (!n) {
        *error = std::string(option) + " needs a whole number, got \"" + *text + "\"";
        return false;
      }
      *out = *n;
      return true;
    };
    auto number = [&](const char* option, std::optional<double>* out) {
      const std::string* text = value(option);
      if (text == nullptr) return false;
      const auto n = NumberArg(*text);
      if (!n) {
        *error = std::string(option) + " needs a number of degrees, got \"" + *text + "\"";
        return false;
      }
      *out = *n;
      return true;
    };
    if (arg == "-o" || arg == "--output") {
      const std::string* path = value("-o");
      if (path == nullptr) return std::nullopt;
      parsed.output_path = *path;
      have_output = true;
    } else if (arg == "--result") {
      const std::string* path = value("--result");
      if (path == nullptr) return std::nullopt;
      parsed.result_path = *path;
    } else if (arg == "--width") {
      if (!whole("--width", &parsed.options.width)) return std::nullopt;
    } else if (arg == "--height") {
      if (!whole("--height", &parsed.options.height)) return std::nullopt;
    } else if (arg == "--view") {
      const std::string* text = value("--view");
      if (text == nullptr) return std::nullopt;
      const auto view = render::ParseViewPreset(*text);
      if (!view) {
        *error = "--view needs iso, top or side, got \"" + *text + "\"";
        return std::nullopt;
      }
      parsed.options.view = *view;
    } else if (arg == "--azimuth") {
      if (!number("--azimuth", &parsed.options.azimuth)) return std::nullopt;
    } else if (arg == "--elevation") {
      if (!number("--elevation", &parsed.options.elevation)) return std::nullopt;
    } else if (arg == "--run") {
      int run = 0;
      if (!whole("--run", &run)) return std::nullopt;
      parsed.options.run = run;
    } else if (arg == "--components") {
      const std::string* text = value("--components");
      if (text == nullptr) return std::nullopt;
      const auto comma = text->find(',');
      const auto i = comma == std::string::npos ? std::nullopt : WholeArg(text->substr(0, comma));
      const auto j = comma == std::string::npos ? std::nullopt : WholeArg(text->substr(comma + 1));
      if (!i || !j) {
        *error = "--components needs two indices as i,j (e.g. 0,1), got \"" + *text + "\"";
        return std::nullopt;
      }
      parsed.options.components = {*i, *j};
    } else if (arg == "--gl") {
      const std::string* text = value("--gl");
      if (text == nullptr) return std::nullopt;
      const auto backend = render::ParseGlBackend(*text);
      if (!backend) {
        *error = "--gl needs auto, osmesa or egl, got \"" + *text + "\"";
        return std::nullopt;
      }
      parsed.backend = *backend;
    } else if (!CommonArg(arg, &parsed.scenario_path, &have_path, &parsed.quiet, error)) {
      return std::nullopt;
    }
  }
  if (!have_path) {
    *error = "missing the scenario file";
    return std::nullopt;
  }
  if (!have_output) {
    *error = "missing -o OUT.png (- for standard output)";
    return std::nullopt;
  }
  return parsed;
}

int RunSnapshot(const SnapshotArgs& args, std::ostream& out, std::ostream& err) {
  const std::string& source = args.scenario_path == "-" ? "<stdin>" : args.scenario_path;
  std::string error;
  auto text = ReadAll(args.scenario_path, &error);
  if (!text) {
    err << "funnelras: " << error << "\n";
    return kExitUsage;
  }
  Scenario scenario;
  try {
    scenario = codec::ScenarioFromJson(codec::ParseJson(*text));
  } catch (const ScenarioError& e) {
    PrintErrors(err, source, e.errors());
    return kExitUsage;
  }
  SynthesisResult result;
  if (args.result_path) {
    auto result_text = ReadAll(*args.result_path, &error);
    if (!result_text) {
      err << "funnelras: " << error << "\n";
      return kExitUsage;
    }
    try {
      result = snapshot::ResultFromJson(codec::ParseJson(*result_text), scenario);
    } catch (const ScenarioError& e) {
      PrintErrors(err, *args.result_path, e.errors());
      return kExitUsage;
    }
  }
  // Options are checked before the synthesis, which may take a while; the run index against
  // one run per start.
  SynthesisResult shape;
  shape.runs.resize(args.result_path ? result.runs.size() : scenario.starts.size());
  const auto option_errors = render::CheckOptions(args.options, scenario, shape);
  if (!option_errors.empty()) {
    for (const auto& e : option_errors) {
      err << "funnelras snapshot: " << FlagFor(e.pointer) << ": " << e.message << "\n";
    }
    return kExitUsage;
  }
  if (!args.result_path) {
    result = Synthesize(scenario);
    if (!args.quiet) {
      for (std::size_t k = 0; k < result.runs.size(); ++k) {
        err << RunSummary(k, result.runs[k]) << "\n";
      }
    }
  }
  try {
    const auto start = std::chrono::steady_clock::now();
    render::Renderer renderer(args.backend);
    const render::Image image = renderer.Render(Problem::Make(scenario), result, args.options);
    const auto png = render::EncodePng(image);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count();
    if (args.output_path == "-") {
      out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
      out.flush();
    } else {
      std::ofstream file(args.output_path, std::ios::binary | std::ios::trunc);
      file.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
      file.close();
      if (!file) {
        err << "funnelras: cannot write " << args.output_path << ": "
            << std::generic_category().message(errno) << "\n";
        return kExitUsage;
      }
    }
    if (!args.quiet) {
      err << "snapshot: " << image.width << "x" << image.height << " "
          << render::ToString(args.options.view) << " view, " << render::ToString(renderer.backend())
          << " (" << renderer.gl_description() << "), " << Short(ms) << " ms"
          << (args.output_path == "-" ? "" : ", written to " + args.output_path) << "\n";
    }
  } catch (const render::RenderError& e) {
    err << "funnelras snapshot: " << e.what() << "\n";
    return kExitRenderFailed;
  }
  return kExitOk;
}

int RunSnapshotCommand(int argc, char** argv) {
  return RunCommand("snapshot", argc, argv, ParseSnapshotArgs, RunSnapshot);
}

#else

int RunSnapshotCommand(int /*argc*/, char** /*argv*/) {
  std::cerr << "funnelras snapshot: not built: the renderer is not part of this build\n";
  return kExitNotBuilt;
}

#endif

void PrintUsage(std::ostream& out) {
  out << "usage:\n"
         "  funnelras synthesize SCENARIO.json [-o RESULT.json] [--max-samples N] [--quiet]\n"
         "      run Algorithm 1 for every start; the result (funnel-ras-result/1) goes to\n"
         "      RESULT.json or standard output, a summary per run to standard error.\n"
         "      SCENARIO.json may be - for standard input. Exit status: 0 every run\n"
         "      succeeded, 1 some run failed or was rejected, 2 unusable input.\n"
         "  funnelras serve [options]      the HTTP API and the browser studio\n"
         "                                 (funnelras serve --help)\n"
#ifdef FUNNELRAS_HAVE_RENDER
         "  funnelras snapshot SCENARIO.json [--result RESULT.json] -o OUT.png\n"
         "                    [--width W] [--height H] [--view iso|top|side]\n"
         "                    [--azimuth DEG] [--elevation DEG] [--run N] [--components i,j]\n"
         "                    [--gl auto|osmesa|egl] [--quiet]\n"
         "      render the funnel tube (x_i, x_j, t) to PNG without a display: the result as\n"
         "      given, or a synthesis of SCENARIO.json. Sizes up to 4096; --components picks\n"
         "      two constrained components (default 0,1); --gl auto tries OSMesa, then EGL.\n"
         "      Exit status: 0 written, 2 unusable input, 4 no GL context or drawing failed.\n"
#else
         "  funnelras snapshot ...         render the funnel tube to PNG (not in this build)\n"
#endif
         "  funnelras --help | --version\n";
}

}  // namespace funnelras::cli
