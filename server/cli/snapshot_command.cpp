#include "snapshot_command.h"

#include <cerrno>
#include <chrono>
#include <fstream>
#include <ostream>
#include <system_error>
#include <utility>

#include "exit_codes.h"
#ifdef FUNNELRAS_HAVE_RENDER
#include "funnelras/codec.h"
#include "funnelras/error.h"
#include "funnelras/snapshot.h"
#include "funnelras/sweep_file.h"
#include "input.h"
#include "run_summary.h"
#include "validators.h"
#endif

namespace funnelras::cli {

#ifdef FUNNELRAS_HAVE_RENDER

namespace {

// Where CheckOptions names the map's fields ("/map/grid/n" is the file's "/grid/n").
constexpr std::string_view kMapPointer = "/map";

// The option a CheckOptions pointer concerns, for messages.
std::string FlagFor(const std::string& pointer) {
  const std::string name = pointer.substr(1, pointer.find('/', 1) - 1);
  return "--" + name;
}

}  // namespace

CLI::App& AddSnapshotCommand(CLI::App& app, SnapshotArgs* args) {
  CLI::App& command = *app.add_subcommand(
      "snapshot",
      "Render the funnel tube (x_i, x_j, t) to PNG without a display.");
  render::SnapshotOptions& options = args->options;
  command.add_option("SCENARIO", args->scenario_path,
                     "the scenario (funnel-ras/1); - reads standard input")
      ->type_name("FILE")
      ->required();
  command.add_option("-o,--output", args->output_path, "the PNG; - writes standard output")
      ->type_name("OUT.png")
      ->required();
  command.add_option("--result", args->result_path, "draw this result instead of synthesizing")
      ->type_name("RESULT.json");
  command.add_option("--map", args->map_path,
                     "draw this where-it-works map (funnel-ras-map/1, from funnelras map) "
                     "on the floor under the arena")
      ->type_name("MAP.json");
  command.add_option("--width", options.width, "pixels, up to 4096")
      ->type_name("W")
      ->capture_default_str();
  command.add_option("--height", options.height, "pixels, up to 4096")
      ->type_name("H")
      ->capture_default_str();
  command
      .add_option_function<std::string>(
          "--view", [&options](const std::string& name) { options.view = *render::ParseViewPreset(name); },
          "camera preset")
      ->type_name("iso|top|side")
      ->check(NameOf(render::ParseViewPreset, "iso|top|side"))
      ->default_str(render::ToString(options.view));
  command.add_option_function<double>(
             "--azimuth", [&options](double degrees) { options.azimuth = degrees; },
             "degrees about the t axis from x_i towards x_j (overrides the view's)")
      ->type_name("DEG");
  command.add_option_function<double>(
             "--elevation", [&options](double degrees) { options.elevation = degrees; },
             "degrees above the (x_i, x_j) plane, -90 to 90 (overrides the view's)")
      ->type_name("DEG");
  command.add_option_function<int>(
             "--run", [&options](int run) { options.run = run; }, "draw this run only")
      ->type_name("N");
  command
      .add_option_function<std::pair<int, int>>(
          "--components",
          [&options](const std::pair<int, int>& ij) { options.components = {ij.first, ij.second}; },
          "the two constrained components drawn as the horizontal axes")
      ->type_name("i,j")
      ->delimiter(',')
      ->default_str("0,1");
  command
      .add_option_function<std::string>(
          "--gl", [args](const std::string& name) { args->backend = *render::ParseGlBackend(name); },
          "the off-screen GL context; auto tries OSMesa, then EGL")
      ->type_name("auto|osmesa|egl")
      ->check(NameOf(render::ParseGlBackend, "auto|osmesa|egl"))
      ->default_str(render::ToString(args->backend));
  command.add_flag("-q,--quiet", args->quiet, "no summary on standard error");
  command.footer(
      "Draws the result as given, or a synthesis of SCENARIO. --components picks two\n"
      "constrained components (indices into the model's).\n"
      "--map draws a map of SCENARIO over the components drawn (the map's grid.components\n"
      "and bounds must be theirs) on the floor, t = 0, in every view: cells that succeed\n"
      "green, fail red, stopped grey; cells with no usable start (in obstacles) left clear.\n"
      "Text is DejaVu Sans (fonts-dejavu-core); FUNNELRAS_FONT names another font file.\n"
      "Exit status: 0 written (failed runs are drawn as failed), 2 unusable input or options,\n"
      "4 no GL context, no font or drawing failed.\n");
  return command;
}

int RunSnapshot(const SnapshotArgs& args, std::ostream& out, std::ostream& err) {
  const std::optional<Problem> read = ReadProblem(args.scenario_path, err);
  if (!read) return kExitUsage;
  const Problem& problem = *read;
  const Scenario& scenario = problem.scenario();
  render::SnapshotOptions options = args.options;
  if (args.map_path) {
    std::string error;
    const auto map_text = ReadAll(*args.map_path, &error);
    if (!map_text) {
      err << "funnelras: " << error << "\n";
      return kExitUsage;
    }
    try {
      snapshot::MapFile map = snapshot::MapFromJson(codec::ParseJson(*map_text));
      if (!args.quiet && !map.scenario_digest.empty() &&
          map.scenario_digest != sweep::ScenarioDigest(scenario)) {
        err << "funnelras snapshot: note: " << *args.map_path << " is a map of "
            << (map.scenario_name.empty() ? "another scenario" : "\"" + map.scenario_name + "\"")
            << " as it was when mapped (digest " << map.scenario_digest
            << "), not of this scenario; drawn as it is\n";
      }
      options.map = std::move(map.layer);
    } catch (const ScenarioError& e) {
      PrintErrors(err, *args.map_path, e.errors());
      return kExitUsage;
    }
  }
  // A missing font is found before a synthesis that may take a while.
  try {
    render::CheckFont();
  } catch (const render::RenderError& e) {
    err << "funnelras snapshot: " << e.what() << "\n";
    return kExitRenderFailed;
  }
  SynthesisResult result;
  if (args.result_path) {
    std::string error;
    auto result_text = ReadAll(*args.result_path, &error);
    if (!result_text) {
      err << "funnelras: " << error << "\n";
      return kExitUsage;
    }
    try {
      result = snapshot::ResultFromJson(codec::ParseJson(*result_text), problem);
    } catch (const ScenarioError& e) {
      PrintErrors(err, *args.result_path, e.errors());
      return kExitUsage;
    }
  }
  // Options are checked before the synthesis, which may take a while; the run index against
  // one run per start.
  SynthesisResult shape;
  shape.runs.resize(args.result_path ? result.runs.size() : scenario.starts.size());
  const auto option_errors = render::CheckOptions(options, scenario, shape);
  if (!option_errors.empty()) {
    for (const auto& e : option_errors) {
      if (e.pointer.rfind(std::string(kMapPointer) + "/", 0) == 0) {
        // The map's own fields, named as in its file.
        err << "funnelras snapshot: " << *args.map_path << ": "
            << e.pointer.substr(kMapPointer.size()) << ": " << e.message << "\n";
      } else {
        err << "funnelras snapshot: " << FlagFor(e.pointer) << ": " << e.message << "\n";
      }
    }
    return kExitUsage;
  }
  if (!args.result_path) {
    result = Synthesize(problem);
    if (!args.quiet) {
      for (std::size_t k = 0; k < result.runs.size(); ++k) {
        err << RunSummary(k, result.runs[k]) << "\n";
      }
    }
  }
  try {
    const auto start = std::chrono::steady_clock::now();
    render::Renderer renderer(args.backend);
    const render::Image image = renderer.Render(problem, result, options);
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

#else

CLI::App& AddSnapshotCommand(CLI::App& app, SnapshotArgs* /*args*/) {
  CLI::App& command =
      *app.add_subcommand("snapshot", "Render the funnel tube to PNG (not in this build).");
  // Whatever follows is not read: the command only says it is not built.
  command.prefix_command();
  return command;
}

int RunSnapshot(const SnapshotArgs& /*args*/, std::ostream& /*out*/, std::ostream& err) {
  err << "funnelras snapshot: not built: the renderer is not part of this build\n";
  return kExitNotBuilt;
}

#endif

}  // namespace funnelras::cli
