// The exported C controller (funnelras export) against the engine, from the outside: the
// header is compiled by gcc as C99 with -Wall -Wextra -Werror -pedantic (and again with
// -DFUNNELRAS_FLOAT32), and a C driver written here
//  - evaluates u and the funnel bounds at the engine's own samples (t, x and α from the
//    engine's trajectory) for comparison with the engine's recorded u and bounds, and
//  - closes the loop in C (its own plant, RK4 with steps of at most kLoopStep landing on the
//    engine's sample times, α advanced by the header's step()) for comparison with the
//    engine's trajectory; the verifier must accept that trajectory.
// Cases: every successful run of every example, and the first 50 property-suite arenas
// (tests/arenas.h) whose run succeeds. All headers go into one C program, one prefix each.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>

#include "arenas.h"
#include "funnelras/codec.h"
#include "funnelras/export.h"
#include "funnelras/leg_scenario.h"
#include "funnelras/problem.h"
#include "funnelras/simulate.h"
#include "funnelras/synthesize.h"
#include "funnelras/verify.h"
#include "test_util.h"

namespace funnelras {
namespace {

namespace fs = std::filesystem;

// The closed loop's largest RK4 step, s (its error control takes smaller ones where needed).
constexpr double kLoopStep = 1e-3;

struct Case {
  std::string name;
  std::string prefix;  // c<k>_
  std::shared_ptr<Problem> problem;
  RunResult run;
  /// The same closed loop re-simulated by the engine at rtol 1e-10 (no early stop, to the
  /// run's end): the reference whose own integration error is far below the comparison's.
  Trajectory tight;
};

Trajectory Tight(const Problem& problem, const RunResult& run) {
  const AdaptiveFunnel funnel = BuildFunnel(problem, run.circumvents);
  const Scenario& arena = problem.arena();
  SimulationOptions options;
  options.rel_tol = 1e-10;
  options.abs_tol = 1e-12;
  options.stop_when_certified = false;
  options.max_steps = 2000000;
  SimulationResult sim = Simulate({.model = problem.model(),
                                   .funnel = funnel,
                                   .gain = arena.params.controller.gain,
                                   .x0 = run.start,
                                   .horizon = run.trajectory.t_end(),
                                   .target = arena.target.box,
                                   .obstacles = arena.obstacles},
                                  options);
  EXPECT_NE(sim.status, SimulationStatus::kFailed) << sim.reason;
  return std::move(sim.trajectory);
}

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void Spit(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

// Runs a shell command; its output goes to `log`. The exit status.
int Shell(const std::string& command, const fs::path& log) {
  const int status = std::system((command + " > " + log.string() + " 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

fs::path WorkDir() {
  const fs::path dir = fs::path(FUNNELRAS_EXPORT_TEST_DIR);
  fs::create_directories(dir);
  return dir;
}

void PutDoubles(std::ofstream& out, const double* values, std::size_t count) {
  out.write(reinterpret_cast<const char*>(values), static_cast<std::streamsize>(count * sizeof(double)));
}

std::vector<double> ReadDoubles(const fs::path& path) {
  const std::string bytes = Slurp(path);
  std::vector<double> values(bytes.size() / sizeof(double));
  std::memcpy(values.data(), bytes.data(), values.size() * sizeof(double));
  return values;
}

// The plant ẋ = f(x) + g(x) u of the case's model, in C, written here from the model's
// definition (MATH.md), not from the header.
std::string Plant(const Case& c) {
  const ModelSpec& spec = c.problem->scenario().model;
  std::ostringstream out;
  out << "static void plant_" << c.prefix << "(const real *x, const real *u, real *xdot) {\n";
  if (spec.kind == "single_integrator") {
    out << "  int i;\n  for (i = 0; i < " << spec.dimension << "; ++i) xdot[i] = u[i];\n";
  } else {
    double cx = 0, cy = 0, shear = 0, swirl = 0;
    for (const auto& [name, value] : spec.parameters) {
      if (name == "current_x") cx = value;
      if (name == "current_y") cy = value;
      if (name == "shear") shear = value;
      if (name == "swirl") swirl = value;
    }
    char drift[256];
    std::snprintf(drift, sizeof drift,
                  "  const real f0 = (real)%.17g + (real)%.17g * x[1];\n"
                  "  const real f1 = (real)%.17g + (real)%.17g * SIN(x[0]);\n",
                  cx, shear, cy, swirl);
    out << drift
        << "  const real c = COS(x[2]), s = SIN(x[2]);\n"
        << "  xdot[0] = f0 + c * u[0] + s * u[1];\n"
        << "  xdot[1] = f1 + s * u[0] - c * u[1];\n"
        << "  xdot[2] = u[2];\n";
  }
  out << "}\n";
  return out.str();
}

// The driver's code for one prefix, stamped by the CASE macro of kDriverHead.
constexpr const char* kDriverHead = R"C(
#include <stdio.h>
#include <stdlib.h>
#include <math.h>
#ifdef FUNNELRAS_FLOAT32
typedef float real;
#define SIN sinf
#define COS cosf
#define LOOP_TOL 1e-5
#else
typedef double real;
#define SIN sin
#define COS cos
#define LOOP_TOL 1e-10
#endif

/* Accepted and rejected steps of one closed loop before it counts as stalled. */
#define MAX_LOOP_STEPS 400000L

static double get(FILE *in) {
  double v;
  if (fread(&v, sizeof v, 1, in) != 1) { fprintf(stderr, "short input\n"); exit(3); }
  return v;
}
static void put(FILE *out, double v) { fwrite(&v, sizeof v, 1, out); }

/* Input: K samples of (t, x, α) from the engine, then K2 times for the closed loop. Output:
 * per sample, the control status, funnel_violated, u and the bounds; then the closed loop from
 * x(0) through the K2 times: status, x, u, α, bounds, ẋ; last the count of refusals in it.
 * The loop: RK4 with step doubling (local error <= LOOP_TOL (1 + |x|), steps <= max_step),
 * α at the stages from the header's step(); a stage outside the funnel rejects the step. */
#define LOOP(P, U)                                                                         \
  /* One RK4 step of size h from (t, x) with α at t, t + h/2, t + h; 0 when every stage   \
   * was inside the funnel. */                                                            \
  static int rk4_##P(const P##state *a0, const P##state *ah, const P##state *a1, real t,    \
                     real h, const real *x, real *x1) {                                    \
    real k1[U##STATE_SIZE], k2[U##STATE_SIZE], k3[U##STATE_SIZE], k4[U##STATE_SIZE];       \
    real y[U##STATE_SIZE], v[U##INPUT_SIZE];                                               \
    int i, bad = 0;                                                                        \
    bad |= P##control(a0, t, x, v);                                                        \
    plant_##P(x, v, k1);                                                                   \
    for (i = 0; i < U##STATE_SIZE; ++i) y[i] = x[i] + h / 2 * k1[i];                       \
    bad |= P##control(ah, t + h / 2, y, v);                                                \
    plant_##P(y, v, k2);                                                                   \
    for (i = 0; i < U##STATE_SIZE; ++i) y[i] = x[i] + h / 2 * k2[i];                       \
    bad |= P##control(ah, t + h / 2, y, v);                                                \
    plant_##P(y, v, k3);                                                                   \
    for (i = 0; i < U##STATE_SIZE; ++i) y[i] = x[i] + h * k3[i];                           \
    bad |= P##control(a1, t + h, y, v);                                                    \
    plant_##P(y, v, k4);                                                                   \
    for (i = 0; i < U##STATE_SIZE; ++i)                                                    \
      x1[i] = x[i] + h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);                      \
    return bad;                                                                            \
  }                                                                                        \
  /* Integrates x and the controller's state s from *t to `to` (adaptive RK4, steps of at  \
   * most max_step, *h the next one): the count of refused steps, or -1 when stalled. */   \
  static int advance_##P(P##state *s, real *x, double *t, double *h, double to,            \
                         double max_step, long *steps) {                                   \
    int i, failures = 0;                                                                   \
    while (*t < to) {                                                                      \
      const int last = *t + *h >= to;                                                      \
      const double step = last ? to - *t : *h;                                             \
      P##state q1 = *s, q2, q3, q4;                                                        \
      real full[U##STATE_SIZE], half[U##STATE_SIZE], two[U##STATE_SIZE];                   \
      double error = 0, factor;                                                            \
      int bad = 0;                                                                         \
      bad |= P##step(&q1, (real)*t, x, (real)(step / 4));                                  \
      q2 = q1;                                                                             \
      bad |= P##step(&q2, (real)(*t + step / 4), x, (real)(step / 4));                     \
      q3 = q2;                                                                             \
      bad |= P##step(&q3, (real)(*t + step / 2), x, (real)(step / 4));                     \
      q4 = q3;                                                                             \
      bad |= P##step(&q4, (real)(*t + 3 * step / 4), x, (real)(step / 4));                 \
      bad |= rk4_##P(s, &q2, &q4, (real)*t, (real)step, x, full);                          \
      bad |= rk4_##P(s, &q1, &q2, (real)*t, (real)(step / 2), x, half);                    \
      bad |= rk4_##P(&q2, &q3, &q4, (real)(*t + step / 2), (real)(step / 2), half, two);   \
      for (i = 0; i < U##STATE_SIZE; ++i) {                                                \
        const double e = fabs((double)two[i] - (double)full[i]) / 15 /                     \
                         (1 + fabs((double)two[i]));                                       \
        if (e > error) error = e;                                                          \
      }                                                                                    \
      if (bad) error = 1e30;                                                               \
      factor = error > 0 ? 0.9 * pow(LOOP_TOL / error, 0.2) : 4;                           \
      if (factor > 4) factor = 4;                                                          \
      if (factor < 0.1) factor = 0.1;                                                      \
      if (++*steps > MAX_LOOP_STEPS) return -1; /* stalled (a broken law) */               \
      if (error <= LOOP_TOL || step < 1e-12) {                                             \
        failures += bad != 0;                                                              \
        for (i = 0; i < U##STATE_SIZE; ++i) x[i] = two[i];                                 \
        *s = q4;                                                                           \
        *t = last ? to : *t + step;                                                        \
        if (!last || factor < 1) *h = step * factor;                                       \
      } else {                                                                             \
        *h = step * factor;                                                                \
      }                                                                                    \
      if (*h > max_step) *h = max_step;                                                    \
    }                                                                                      \
    return failures;                                                                       \
  }
#define CASE(P, U)                                                                         \
  LOOP(P, U)                                                                               \
  static int case_##P(FILE *in, FILE *out, double max_step) {                              \
    long K = (long)get(in), k, i;                                                          \
    double *ts = (double *)malloc(sizeof(double) * (size_t)(K > 0 ? K : 1));               \
    real x0[U##STATE_SIZE];                                                                \
    P##state s;                                                                            \
    int failures = 0;                                                                      \
    long steps = 0;                                                                        \
    P##init(&s);                                                                           \
    for (i = 0; i < U##STATE_SIZE; ++i) x0[i] = 0;                                         \
    for (k = 0; k < K; ++k) {                                                              \
      real x[U##STATE_SIZE], u[U##INPUT_SIZE], lo[U##CONSTRAINED_SIZE], hi[U##CONSTRAINED_SIZE]; \
      int status;                                                                          \
      ts[k] = get(in);                                                                     \
      for (i = 0; i < U##STATE_SIZE; ++i) x[i] = (real)get(in);                            \
      for (i = 0; i < U##ALPHA_SIZE; ++i) s.alpha[i] = (real)get(in);                      \
      if (k == 0) for (i = 0; i < U##STATE_SIZE; ++i) x0[i] = x[i];                        \
      for (i = 0; i < U##INPUT_SIZE; ++i) u[i] = 0;                                        \
      status = P##control(&s, (real)ts[k], x, u);                                          \
      put(out, status);                                                                    \
      put(out, P##funnel_violated(&s, (real)ts[k], x));                                    \
      P##funnel(&s, (real)ts[k], lo, hi);                                                  \
      for (i = 0; i < U##INPUT_SIZE; ++i) put(out, u[i]);                                  \
      for (i = 0; i < U##CONSTRAINED_SIZE; ++i) put(out, lo[i]);                           \
      for (i = 0; i < U##CONSTRAINED_SIZE; ++i) put(out, hi[i]);                           \
    }                                                                                      \
    {                                                                                      \
      real x[U##STATE_SIZE];                                                               \
      double t, h = max_step;                                                              \
      K = (long)get(in);                                                                   \
      free(ts);                                                                            \
      ts = (double *)malloc(sizeof(double) * (size_t)(K > 0 ? K : 1));                     \
      for (k = 0; k < K; ++k) ts[k] = get(in);                                             \
      t = ts[0];                                                                           \
      for (i = 0; i < U##STATE_SIZE; ++i) x[i] = x0[i];                                    \
      P##init(&s);                                                                         \
      for (k = 0; k < K; ++k) {                                                            \
        real u[U##INPUT_SIZE], lo[U##CONSTRAINED_SIZE], hi[U##CONSTRAINED_SIZE];           \
        real xdot[U##STATE_SIZE];                                                          \
        int status;                                                                        \
        {                                                                                  \
          const int r = advance_##P(&s, x, &t, &h, ts[k], max_step, &steps);               \
          if (r < 0) { /* stalled (a broken law): give up on the rest */                   \
            failures += 1;                                                                 \
            t = ts[K - 1];                                                                 \
          } else {                                                                         \
            failures += r;                                                                 \
          }                                                                                \
        }                                                                                  \
        for (i = 0; i < U##INPUT_SIZE; ++i) u[i] = 0;                                      \
        status = P##control(&s, (real)ts[k], x, u);                                        \
        P##funnel(&s, (real)ts[k], lo, hi);                                                \
        plant_##P(x, u, xdot);                                                             \
        put(out, status);                                                                  \
        for (i = 0; i < U##STATE_SIZE; ++i) put(out, x[i]);                                \
        for (i = 0; i < U##INPUT_SIZE; ++i) put(out, u[i]);                                \
        for (i = 0; i < U##ALPHA_SIZE; ++i) put(out, s.alpha[i]);                          \
        for (i = 0; i < U##CONSTRAINED_SIZE; ++i) put(out, lo[i]);                         \
        for (i = 0; i < U##CONSTRAINED_SIZE; ++i) put(out, hi[i]);                         \
        for (i = 0; i < U##STATE_SIZE; ++i) put(out, xdot[i]);                             \
      }                                                                                    \
    }                                                                                      \
    put(out, failures);                                                                    \
    fprintf(stderr, "%ld steps\n", steps);                                                \
    free(ts);                                                                              \
    return 0;                                                                              \
  }
)C";

std::string Upper(std::string text) {
  for (char& c : text) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return text;
}

// Every successful run of every example, then property-suite arenas until 50 succeed.
const std::vector<Case>& Cases() {
  static const std::vector<Case> cases = [] {
    std::vector<Case> out;
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(FUNNELRAS_EXAMPLES_DIR)) {
      if (entry.path().extension() == ".json") files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    for (const fs::path& file : files) {
      std::shared_ptr<Problem> problem;
      try {
        problem = std::make_shared<Problem>(codec::ProblemFromJson(codec::ParseJson(Slurp(file))));
      } catch (const ScenarioError&) {
        continue;  // task1-paper-mu.json: invalid on purpose (Erratum 3)
      }
      const SynthesisResult result = Synthesize(*problem);
      for (std::size_t k = 0; k < result.runs.size(); ++k) {
        if (result.runs[k].status != RunStatus::kSuccess) continue;
        out.push_back({file.stem().string() + "/run" + std::to_string(k),
                       "c" + std::to_string(out.size()) + "_", problem, result.runs[k],
                       Tight(*problem, result.runs[k])});
      }
    }
    arenas::SplitMix64 rng(20261213);  // the property suite's seed
    int taken = 0;
    for (int index = 0; taken < 50 && index < 1000; ++index) {
      Scenario s = arenas::PropertyArena(rng, index);
      if (!Validate(s).empty()) continue;
      auto problem = std::make_shared<Problem>(Problem::Make(std::move(s)));
      const SynthesisResult result = Synthesize(*problem);
      if (result.runs[0].status != RunStatus::kSuccess) continue;
      out.push_back({problem->scenario().name, "c" + std::to_string(out.size()) + "_", problem,
                     result.runs[0], Tight(*problem, result.runs[0])});
      ++taken;
    }
    return out;
  }();
  return cases;
}

// One build of the driver over every case's header: its path, or empty after a failure
// (with the compiler's messages in `log`).
fs::path BuildDriver(const std::string& variant, const std::string& extra_flags, std::string* log) {
  const fs::path dir = WorkDir() / variant;
  fs::create_directories(dir);
  std::ostringstream driver;
  driver << kDriverHead;
  for (const Case& c : Cases()) {
    exporter::ExportOptions options;
    options.prefix = c.prefix;
    options.source = c.name;
    const exporter::ExportRun run{0, c.run.status, c.run.reason, c.run.circumvents, {}};
    Spit(dir / (c.prefix + "controller.h"), exporter::ExportC(*c.problem, run, options));
    driver << "#include \"" << c.prefix << "controller.h\"\n" << Plant(c) << "CASE(" << c.prefix
           << ", " << Upper(c.prefix) << ")\n";
  }
  driver << "int main(int argc, char **argv) {\n"
         << "  FILE *in, *out;\n  int which, r = 2;\n"
         << "  if (argc != 5) return 2;\n"
         << "  which = atoi(argv[1]);\n"
         << "  in = fopen(argv[2], \"rb\");\n  out = fopen(argv[3], \"wb\");\n"
         << "  if (!in || !out) return 2;\n"
         << "  switch (which) {\n";
  for (std::size_t k = 0; k < Cases().size(); ++k) {
    driver << "    case " << k << ": r = case_" << Cases()[k].prefix << "(in, out, atof(argv[4])); break;\n";
  }
  driver << "  }\n  fclose(in);\n  fclose(out);\n  return r;\n}\n";
  Spit(dir / "driver.c", driver.str());
  const fs::path exe = dir / "driver";
  const std::string command = std::string(FUNNELRAS_GCC) +
                              " -std=c99 -Wall -Wextra -Werror -pedantic -O2 " + extra_flags +
                              " -I" + dir.string() + " " + (dir / "driver.c").string() + " -o " +
                              exe.string() + " -lm";
  const int status = Shell(command, dir / "gcc.log");
  *log = command + "\n" + Slurp(dir / "gcc.log");
  return status == 0 ? exe : fs::path();
}

struct Deviation {
  double u_sample = 0.0;      // |Δu| / max(1, ‖u‖∞) at the engine's samples
  double bound_sample = 0.0;  // |Δγ| at the engine's samples
  double x_loop = 0.0;        // |Δx| of the closed loop at the engine's times
  double x_tight = 0.0;       // |Δx| of the closed loop against the engine at rtol 1e-10
  double u_tight = 0.0;       // |Δu| / max(1, ‖u‖∞) of the same
  double u_sample_median = 0.0;
  double u_loop = 0.0;        // |Δu| / max(1, ‖u‖∞) of the closed loop
  double u_loop_median = 0.0; // the median over samples of the same
  std::string x_loop_where, u_sample_where;
};

struct Outcome {
  Deviation d;
  int control_refusals = 0;  // samples where control() refused
  int loop_failures = 0;     // non-OK statuses in the closed loop
  Trajectory loop;
};

// Runs the driver on case k.
Outcome RunCase(const fs::path& driver, std::size_t k) {
  const Case& c = Cases()[k];
  const Trajectory& tr = c.run.trajectory;
  const ControlAffineModel& model = c.problem->model();
  const auto n = static_cast<std::size_t>(model.state_size());
  const auto m = static_cast<std::size_t>(model.input_size());
  const auto nc = static_cast<std::size_t>(model.constrained_size());
  const auto na = static_cast<std::size_t>(tr.alpha.front().size());
  const fs::path dir = driver.parent_path();
  const fs::path in_path = dir / (c.prefix + "in.bin"), out_path = dir / (c.prefix + "out.bin");
  // The loop's output times: the run's samples and the tight reference's, merged.
  std::vector<double> times = tr.t;
  times.insert(times.end(), c.tight.t.begin(), c.tight.t.end());
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  {
    std::ofstream in(in_path, std::ios::binary | std::ios::trunc);
    const double count = static_cast<double>(tr.size());
    PutDoubles(in, &count, 1);
    for (std::size_t s = 0; s < tr.size(); ++s) {
      PutDoubles(in, &tr.t[s], 1);
      PutDoubles(in, tr.x[s].data(), n);
      PutDoubles(in, tr.alpha[s].data(), na);
    }
    const double loop_count = static_cast<double>(times.size());
    PutDoubles(in, &loop_count, 1);
    PutDoubles(in, times.data(), times.size());
  }
  char step[32];
  std::snprintf(step, sizeof step, "%.17g", kLoopStep);
  const std::string command = driver.string() + " " + std::to_string(k) + " " + in_path.string() +
                              " " + out_path.string() + " " + step;
  Outcome o;
  EXPECT_EQ(Shell(command, dir / (c.prefix + "run.log")), 0) << c.name << ": " << command;
  const std::vector<double> out = ReadDoubles(out_path);
  const std::size_t per_sample = 2 + m + 2 * nc;
  const std::size_t per_loop = 1 + n + m + na + 2 * nc + n;
  const std::size_t expected = tr.size() * per_sample + times.size() * per_loop + 1;
  EXPECT_EQ(out.size(), expected) << c.name;
  if (out.size() != expected) return o;
  const auto relative = [](const Vector& engine, const double* ours, std::size_t size) {
    double scale = 1.0, worst = 0.0;
    for (std::size_t i = 0; i < size; ++i) scale = std::max(scale, std::abs(engine[static_cast<Eigen::Index>(i)]));
    for (std::size_t i = 0; i < size; ++i) {
      worst = std::max(worst, std::abs(ours[i] - engine[static_cast<Eigen::Index>(i)]) / scale);
    }
    return worst;
  };
  std::size_t at = 0;
  std::vector<double> sample_devs;
  for (std::size_t s = 0; s < tr.size(); ++s, at += per_sample) {
    const double* row = &out[at];
    if (row[0] != 0.0) ++o.control_refusals;
    EXPECT_EQ(row[0], row[1] == 0.0 ? 0.0 : row[0]) << "funnel_violated disagrees with control";
    const double du = relative(tr.u[s], row + 2, m);
    sample_devs.push_back(du);
    if (du > o.d.u_sample) {
      o.d.u_sample = du;
      o.d.u_sample_where = c.name + " t = " + std::to_string(tr.t[s]);
    }
    for (std::size_t i = 0; i < nc; ++i) {
      const auto ii = static_cast<Eigen::Index>(i);
      o.d.bound_sample = std::max({o.d.bound_sample, std::abs(row[2 + m + i] - tr.lower[s][ii]),
                                   std::abs(row[2 + m + nc + i] - tr.upper[s][ii])});
    }
  }
  std::sort(sample_devs.begin(), sample_devs.end());
  o.d.u_sample_median = sample_devs[sample_devs.size() / 2];
  std::vector<double> u_devs;
  Trajectory& loop = o.loop;
  std::size_t in_run = 0, in_tight = 0;
  for (std::size_t s = 0; s < times.size(); ++s, at += per_loop) {
    const double* row = &out[at];
    if (row[0] != 0.0) ++o.loop_failures;
    const double* x = row + 1;
    const double* u = x + n;
    const double* alpha = u + m;
    const double* lo = alpha + na;
    const double* hi = lo + nc;
    const double* xdot = hi + nc;
    const auto deviation = [&](const Vector& engine) {
      double worst = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        worst = std::max(worst, std::abs(x[i] - engine[static_cast<Eigen::Index>(i)]));
      }
      return worst;
    };
    if (in_tight < c.tight.size() && c.tight.t[in_tight] == times[s]) {
      o.d.x_tight = std::max(o.d.x_tight, deviation(c.tight.x[in_tight]));
      o.d.u_tight = std::max(o.d.u_tight, relative(c.tight.u[in_tight], u, m));
      ++in_tight;
    }
    if (in_run < tr.size() && tr.t[in_run] == times[s]) {
      const double dx = deviation(tr.x[in_run]);
      if (dx > o.d.x_loop) {
        o.d.x_loop = dx;
        o.d.x_loop_where = c.name + " t = " + std::to_string(times[s]);
      }
      const double du = relative(tr.u[in_run], u, m);
      u_devs.push_back(du);
      o.d.u_loop = std::max(o.d.u_loop, du);
      ++in_run;
    }
    loop.t.push_back(times[s]);
    loop.x.push_back(Eigen::Map<const Vector>(x, static_cast<Eigen::Index>(n)));
    loop.u.push_back(Eigen::Map<const Vector>(u, static_cast<Eigen::Index>(m)));
    loop.alpha.push_back(Eigen::Map<const Vector>(alpha, static_cast<Eigen::Index>(na)));
    loop.lower.push_back(Eigen::Map<const Vector>(lo, static_cast<Eigen::Index>(nc)));
    loop.upper.push_back(Eigen::Map<const Vector>(hi, static_cast<Eigen::Index>(nc)));
    loop.xdot.push_back(Eigen::Map<const Vector>(xdot, static_cast<Eigen::Index>(n)));
  }
  EXPECT_EQ(in_run, tr.size());
  EXPECT_EQ(in_tight, c.tight.size());
  o.loop_failures += static_cast<int>(out.back());
  std::sort(u_devs.begin(), u_devs.end());
  o.d.u_loop_median = u_devs[u_devs.size() / 2];
  return o;
}

// What each variant must reach (the figures measured are printed; README.md quotes them).
struct Bounds {
  double u_sample;         // |Δu| / max(1, ‖u‖∞) at the engine's samples, every sample
  double u_sample_median;  // ... its median over a run's samples, in every run
  double bound_sample;     // |Δγ| at the engine's samples
  double x_loop;           // closed loop against the run's own trajectory (rtol 1e-6)
  double x_tight;          // closed loop against the engine at rtol 1e-10
  double u_tight;          // ... and its input, relative
  std::size_t unverified;  // closed loops the verifier may refuse
};

void CheckVariant(const std::string& variant, const std::string& flags, const Bounds& bounds) {
  const auto start = std::chrono::steady_clock::now();
  ASSERT_GE(Cases().size(), 55u);
  std::string log;
  const fs::path driver = BuildDriver(variant, flags, &log);
  ASSERT_FALSE(driver.empty()) << log;
  Deviation worst;
  int verified = 0;
  for (std::size_t k = 0; k < Cases().size(); ++k) {
    const Case& c = Cases()[k];
    const Outcome o = RunCase(driver, k);
    EXPECT_EQ(o.control_refusals, 0) << c.name;
    EXPECT_EQ(o.loop_failures, 0) << c.name;
    EXPECT_LE(o.d.u_sample, bounds.u_sample) << c.name << " at " << o.d.u_sample_where;
    EXPECT_LE(o.d.bound_sample, bounds.bound_sample) << c.name;
    EXPECT_LE(o.d.x_loop, bounds.x_loop) << c.name << " at " << o.d.x_loop_where;
    EXPECT_LE(o.d.x_tight, bounds.x_tight) << c.name;
    EXPECT_LE(o.d.u_tight, bounds.u_tight) << c.name;
    EXPECT_LE(o.d.u_sample_median, bounds.u_sample_median) << c.name;
    if (o.loop.empty()) continue;
    const Verification v = Verify(*c.problem, c.run.circumvents, o.loop);
    if (v.ok()) {
      ++verified;
    } else {
      std::printf("%s: %s closed loop not verified: %s\n", variant.c_str(), c.name.c_str(),
                  v.violations.empty() ? "" : v.violations.front().c_str());
    }
    if (o.d.u_sample > worst.u_sample) {
      worst.u_sample = o.d.u_sample;
      worst.u_sample_where = o.d.u_sample_where;
    }
    worst.bound_sample = std::max(worst.bound_sample, o.d.bound_sample);
    worst.x_tight = std::max(worst.x_tight, o.d.x_tight);
    worst.u_tight = std::max(worst.u_tight, o.d.u_tight);
    worst.u_sample_median = std::max(worst.u_sample_median, o.d.u_sample_median);
    if (o.d.x_loop > worst.x_loop) {
      worst.x_loop = o.d.x_loop;
      worst.x_loop_where = o.d.x_loop_where;
    }
    worst.u_loop = std::max(worst.u_loop, o.d.u_loop);
    worst.u_loop_median = std::max(worst.u_loop_median, o.d.u_loop_median);
  }
  EXPECT_GE(static_cast<std::size_t>(verified) + bounds.unverified, Cases().size());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "%s: %zu runs; at the engine's samples: max |du|/max(1,|u|) %.3g (%s), worst median %.3g, "
      "max |d gamma| %.3g;\n"
      "  closed loop (RK4, step <= %g s): max |dx| %.3g (%s), max |du|/max(1,|u|) %.3g, worst "
      "median %.3g;\n  against the engine at rtol 1e-10: max |dx| %.3g, max |du|/max(1,|u|) %.3g; "
      "verified %d of %zu; %.1f s\n",
      variant.c_str(), Cases().size(), worst.u_sample, worst.u_sample_where.c_str(),
      worst.u_sample_median,
      worst.bound_sample, kLoopStep, worst.x_loop, worst.x_loop_where.c_str(), worst.u_loop,
      worst.u_loop_median, worst.x_tight, worst.u_tight,
      verified, Cases().size(), seconds);
  ::testing::Test::RecordProperty("max_u_sample", std::to_string(worst.u_sample));
  ::testing::Test::RecordProperty("max_x_loop", std::to_string(worst.x_loop));
}

// Measured (README.md): at the samples u 8.8e-9, bounds bit for bit; the loop 1.7e-9 from the
// engine at rtol 1e-10 (u 4.9e-5) and 7.4e-5 from the run itself, whose Dormand-Prince at
// rtol 1e-6 shifts the steep circumvent edges in time; every loop verified.
TEST(ExportTest, DoubleMatchesTheEngine) {
  CheckVariant("double", "", {1e-6, 1e-12, 1e-9, 1e-3, 1e-6, 1e-4, 0});
}

// float32: t, x and the data rounded to 24 bits. Measured: at the samples u 1.0e-4 (worst
// run's median), 7.0 at worst, on a circumvent edge where ê is near ±1; bounds 1.6e-3; the
// loop 4.5e-4 from the engine at rtol 1e-10; 54 of 56 loops verified: the unverified ones end
// in the target but their float α leaves the certificate of stay unmet at the end.
TEST(ExportTest, Float32MatchesTheEngineLoosely) {
  CheckVariant("float32", "-DFUNNELRAS_FLOAT32", {20.0, 2e-4, 1e-2, 2e-3, 2e-3, 50.0, 4});
}

}  // namespace
}  // namespace funnelras

namespace funnelras {
namespace {

// The paper figure's first run, exported with `prefix`.
std::string PaperHeader(const std::string& prefix, const Problem& problem, const RunResult& run) {
  exporter::ExportOptions options;
  options.prefix = prefix;
  return exporter::ExportC(problem, {0, run.status, run.reason, run.circumvents, {}}, options);
}

// float builds use no double arithmetic (a microcontroller without a double FPU).
TEST(ExportTest, Float32HeaderHasNoDoubleArithmetic) {
  const Problem problem = Problem::Make(testing::PaperFig());
  const SynthesisResult result = Synthesize(problem);
  const fs::path dir = WorkDir() / "alone";
  fs::create_directories(dir);
  Spit(dir / "f_controller.h", PaperHeader("f_", problem, result.runs[0]));
  Spit(dir / "alone.c",
       "#include \"f_controller.h\"\n"
       "int use(f_state *s, const f_real *x, f_real *u, f_real *lo, f_real *hi);\n"
       "int use(f_state *s, const f_real *x, f_real *u, f_real *lo, f_real *hi) {\n"
       "  f_init(s);\n"
       "  return f_control(s, 0.5f, x, u) + f_funnel(s, 0.5f, lo, hi) +\n"
       "         f_funnel_violated(s, 0.5f, x) + f_step(s, 0.5f, x, 0.01f);\n"
       "}\n");
  for (const std::string flags : {"-DFUNNELRAS_FLOAT32 -Wdouble-promotion -Wfloat-conversion",
                                  "-Wfloat-conversion"}) {
    const std::string command = std::string(FUNNELRAS_GCC) +
                                " -std=c99 -Wall -Wextra -Werror -pedantic -O2 -c " + flags +
                                " " + (dir / "alone.c").string() + " -o " +
                                (dir / "alone.o").string();
    EXPECT_EQ(Shell(command, dir / "gcc.log"), 0) << command << "\n" << Slurp(dir / "gcc.log");
  }
}

// A model of one's own: the header calls the user's input map when <P>USER_INVERSE is
// defined. Here g = 2 g_omni, so u must be half the built-in omnidirectional one.
TEST(ExportTest, UserInverseHookIsUsed) {
  const Problem problem = Problem::Make(testing::PaperFig());
  const SynthesisResult result = Synthesize(problem);
  const RunResult& run = result.runs[0];
  ASSERT_EQ(run.status, RunStatus::kSuccess);
  const fs::path dir = WorkDir() / "hook";
  fs::create_directories(dir);
  Spit(dir / "b_controller.h", PaperHeader("b_", problem, run));
  Spit(dir / "h_controller.h", PaperHeader("h_", problem, run));
  std::ostringstream c;
  c << "#include <math.h>\n#include <stdio.h>\n"
    << "#include \"b_controller.h\"\n#define H_USER_INVERSE\n#include \"h_controller.h\"\n"
    << "void h_user_inverse(const h_real *x, const h_real *v, h_real *u) {\n"
    << "  const double c = cos(x[2]), s = sin(x[2]);\n"
    << "  u[0] = -0.5 * (c * v[0] + s * v[1]);\n  u[1] = -0.5 * (s * v[0] - c * v[1]);\n"
    << "  u[2] = -0.5 * v[2];\n}\n"
    << "int main(void) {\n  int bad = 0, k, i;\n";
  const Trajectory& tr = run.trajectory;
  c << "  static const double t[] = {";
  const std::size_t step = std::max<std::size_t>(1, tr.size() / 50);
  std::vector<std::size_t> picks;
  for (std::size_t s = 0; s < tr.size(); s += step) picks.push_back(s);
  char buffer[128];  // three %.17g of up to 24 characters each, and the braces
  for (std::size_t s : picks) {
    std::snprintf(buffer, sizeof buffer, "%.17g, ", tr.t[s]);
    c << buffer;
  }
  c << "};\n  static const double x[][3] = {";
  for (std::size_t s : picks) {
    std::snprintf(buffer, sizeof buffer, "{%.17g, %.17g, %.17g}, ", tr.x[s][0], tr.x[s][1], tr.x[s][2]);
    c << buffer;
  }
  c << "};\n  static const double a[][B_ALPHA_SLOTS] = {";
  for (std::size_t s : picks) {
    c << "{";
    for (Eigen::Index k = 0; k < tr.alpha[s].size(); ++k) {
      std::snprintf(buffer, sizeof buffer, "%.17g, ", tr.alpha[s][k]);
      c << buffer;
    }
    c << "}, ";
  }
  c << "};\n"
    << "  for (k = 0; k < " << picks.size() << "; ++k) {\n"
    << "    b_state bs; h_state hs; double ub[3], uh[3];\n"
    << "    b_init(&bs); h_init(&hs);\n"
    << "    for (i = 0; i < B_ALPHA_SIZE; ++i) bs.alpha[i] = hs.alpha[i] = a[k][i];\n"
    << "    if (b_control(&bs, t[k], x[k], ub) || h_control(&hs, t[k], x[k], uh)) { bad++; continue; }\n"
    << "    for (i = 0; i < 3; ++i) if (fabs(uh[i] - 0.5 * ub[i]) > 1e-12 * (1 + fabs(ub[i]))) bad++;\n"
    << "  }\n  printf(\"%d\\n\", bad);\n  return bad != 0;\n}\n";
  Spit(dir / "hook.c", c.str());
  const std::string build = std::string(FUNNELRAS_GCC) +
                            " -std=c99 -Wall -Wextra -Werror -pedantic -O2 " +
                            (dir / "hook.c").string() + " -o " + (dir / "hook").string() + " -lm";
  ASSERT_EQ(Shell(build, dir / "gcc.log"), 0) << build << "\n" << Slurp(dir / "gcc.log");
  EXPECT_EQ(Shell((dir / "hook").string(), dir / "run.log"), 0) << Slurp(dir / "run.log");
}

TEST(ExportTest, OnlyVerifiedRunsAreExported) {
  SynthesisResult result;
  result.runs.resize(3);
  result.runs[0].status = RunStatus::kFailed;
  result.runs[0].reason = "iteration cap";
  result.runs[1].status = RunStatus::kSuccess;
  result.runs[2].status = RunStatus::kRejected;
  EXPECT_EQ(exporter::ChooseRun(result, std::nullopt).index, 1);
  EXPECT_EQ(exporter::ChooseRun(result, 1).index, 1);
  try {
    exporter::ChooseRun(result, 0);
    ADD_FAILURE() << "a failed run was exported";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.errors().front().pointer, "/run");
    EXPECT_NE(e.errors().front().message.find("iteration cap"), std::string::npos);
  }
  EXPECT_THROW(exporter::ChooseRun(result, 3), ScenarioError);
  result.runs[1].status = RunStatus::kStopped;
  EXPECT_THROW(exporter::ChooseRun(result, std::nullopt), ScenarioError);
  const Problem problem = Problem::Make(testing::PaperFig());
  EXPECT_THROW(exporter::ExportC(problem, {0, RunStatus::kFailed, "", {}, {}}, {}),
               std::invalid_argument);
}

TEST(ExportTest, PrefixMustBeACIdentifier) {
  EXPECT_EQ(exporter::PrefixProblem("funnelras_"), "");
  EXPECT_EQ(exporter::PrefixProblem("robot2_"), "");
  for (const char* bad : {"", "2robot", "my-robot", "__x", "_X", "a b", "x*/"}) {
    EXPECT_NE(exporter::PrefixProblem(bad), "") << bad;
  }
}

}  // namespace
}  // namespace funnelras

namespace funnelras {
namespace {

// --result: a result document keeps every digit of the circumvents, so the header exported
// from it is the one exported from the synthesis itself; bad documents name the field.
TEST(ExportTest, FromAResultDocumentIsTheSameHeader) {
  const Problem problem = Problem::Make(testing::PaperFig());
  const SynthesisResult result = Synthesize(problem);
  const nlohmann::json document = codec::ResultToJson(problem.scenario(), result);
  for (int k = 0; k < static_cast<int>(result.runs.size()); ++k) {
    if (result.runs[static_cast<std::size_t>(k)].status != RunStatus::kSuccess) continue;
    const exporter::ExportRun from_memory = exporter::ChooseRun(result, k);
    const exporter::ExportRun from_json = exporter::ChooseRun(document, problem, k);
    EXPECT_EQ(exporter::ExportC(problem, from_json, {}), exporter::ExportC(problem, from_memory, {}))
        << "run " << k;
  }
  // A result whose later starts the deadline never reached is read: run 0 is still exported,
  // and a run never attempted is refused at --run, not as a bad document.
  nlohmann::json partial = document;
  partial["runs"][2]["status"] = "not_attempted";
  EXPECT_EQ(exporter::ChooseRun(partial, problem, 0).index, 0);
  try {
    exporter::ChooseRun(partial, problem, 2, "/result", "/run");
    ADD_FAILURE() << "a run never attempted was exported";
  } catch (const ScenarioError& e) {
    ASSERT_EQ(e.errors().size(), 1u);
    EXPECT_EQ(e.errors()[0].pointer, "/run");
    EXPECT_NE(e.errors()[0].message.find("not_attempted"), std::string::npos) << e.errors()[0].message;
  }
  EXPECT_EQ(exporter::RunIndexProblem(3, 3).rfind("there is no run 3", 0), 0u);
  EXPECT_TRUE(exporter::RunIndexProblem(2, 3).empty());
  EXPECT_TRUE(exporter::RunIndexProblem(std::nullopt, 0).empty());
  nlohmann::json broken = document;
  broken["runs"][0]["circumvents"][0]["radius"] = -1.0;
  broken["runs"][0]["circumvents"][0]["side"] = "left";
  try {
    exporter::ChooseRun(broken, problem, 0, "/result");
    ADD_FAILURE() << "a broken result was read";
  } catch (const ScenarioError& e) {
    ASSERT_EQ(e.errors().size(), 2u);
    EXPECT_EQ(e.errors()[0].pointer, "/result/runs/0/circumvents/0/side");
    EXPECT_EQ(e.errors()[1].pointer, "/result/runs/0/circumvents/0/radius");
  }
}

}  // namespace
}  // namespace funnelras

namespace funnelras {
namespace {

// The driver of a chained header (prefix g_), after kDriverHead and the plant: the closed loop
// from x0 through the engine's sample times, each with the leg the engine's sample belongs to.
// Per time: the chain's control() status and u, its leg_at(t) and leg(state), x; then that
// sample's own leg answered directly (its control() status and u, α, bounds, and ẋ with that
// u); last the count of refused steps (-1 when stalled).
constexpr const char* kChainMain = R"C(
LOOP(g_, G_)
int main(int argc, char **argv) {
  FILE *in, *out;
  long K, k, steps = 0;
  int i, failures = 0;
  double *ts, t, h, max_step;
  int *legs;
  real x[G_STATE_SIZE];
  g_state s;
  if (argc != 4) return 2;
  in = fopen(argv[1], "rb");
  out = fopen(argv[2], "wb");
  if (!in || !out) return 2;
  h = max_step = atof(argv[3]);
  K = (long)get(in);
  ts = (double *)malloc(sizeof(double) * (size_t)K);
  legs = (int *)malloc(sizeof(int) * (size_t)K);
  for (k = 0; k < K; ++k) {
    ts[k] = get(in);
    legs[k] = (int)get(in);
  }
  for (i = 0; i < G_STATE_SIZE; ++i) x[i] = (real)get(in);
  g_init(&s);
  t = ts[0];
  for (k = 0; k < K; ++k) {
    real u[G_INPUT_SIZE], v[G_INPUT_SIZE], lo[G_CONSTRAINED_SIZE], hi[G_CONSTRAINED_SIZE];
    real xdot[G_STATE_SIZE];
    int status, own = -1;
    const int r = advance_g_(&s, x, &t, &h, ts[k], max_step, &steps);
    if (r < 0) {
      failures = -1;
      break;
    }
    failures += r;
    for (i = 0; i < G_INPUT_SIZE; ++i) u[i] = v[i] = 0;
    status = g_control(&s, (real)ts[k], x, u);
    put(out, status);
    for (i = 0; i < G_INPUT_SIZE; ++i) put(out, u[i]);
    put(out, g_leg_at((real)ts[k]));
    put(out, g_leg(&s));
    for (i = 0; i < G_STATE_SIZE; ++i) put(out, x[i]);
    switch (legs[k]) {
@LEGS@    default: break;
    }
    plant_g_(x, v, xdot);
    for (i = 0; i < G_STATE_SIZE; ++i) put(out, xdot[i]);
  }
  put(out, failures);
  fclose(in);
  fclose(out);
  free(ts);
  free(legs);
  return 0;
}
)C";

// Leg k of the driver's switch: the sample's own leg at its own time, from the chain's state.
std::string ChainLegCase(std::size_t k) {
  std::string text = R"C(    case @k@: {
      const real local = (real)ts[k] - g_t_begin[@k@];
      own = g_leg@k@_control(&s.leg@k@, local, x, v);
      g_leg@k@_funnel(&s.leg@k@, local, lo, hi);
      put(out, own);
      for (i = 0; i < G_INPUT_SIZE; ++i) put(out, v[i]);
      for (i = 0; i < G_LEG@k@_ALPHA_SIZE; ++i) put(out, s.leg@k@.alpha[i]);
      for (i = 0; i < G_CONSTRAINED_SIZE; ++i) put(out, lo[i]);
      for (i = 0; i < G_CONSTRAINED_SIZE; ++i) put(out, hi[i]);
      break;
    }
)C";
  for (std::size_t at = text.find("@k@"); at != std::string::npos; at = text.find("@k@", at)) {
    text.replace(at, 3, std::to_string(k));
  }
  return text;
}

// The chain re-simulated by the engine at rtol 1e-10 (Tight), leg by leg, each leg from the
// tight chain's own switching state; `leg_of` gets each sample's leg.
Trajectory TightChain(const Problem& problem, const RunResult& run, std::vector<std::size_t>* leg_of) {
  Trajectory out;
  Vector x = run.start;
  for (std::size_t k = 0; k < run.legs.size(); ++k) {
    const Leg& leg = run.legs[k];
    const Problem own = Problem::Make(
        LegScenario(problem.scenario(), leg.state_space, leg.target, leg.rho_inf, x));
    RunResult part;
    part.start = x;
    part.circumvents = leg.circumvents;
    part.trajectory.t = {leg.t_switch - leg.t_begin};
    const Trajectory tight = Tight(own, part);
    for (std::size_t s = 0; s < tight.size(); ++s) {
      out.t.push_back(tight.t[s] + leg.t_begin);
      out.x.push_back(tight.x[s]);
      out.u.push_back(tight.u[s]);
      out.alpha.push_back(tight.alpha[s]);
      leg_of->push_back(k);
    }
    x = tight.x.back();
  }
  return out;
}

// One row of kChainMain's output: the chain's answer, x, then the sample's own leg's answer.
struct ChainRow {
  double status, leg_at, leg_state;
  const double *u, *x;
  double own_status;
  const double *own_u, *alpha, *lower, *upper, *xdot;
};

// kChainMain (built in `dir`) through `times`, each with its own leg, from x0: the rows, and
// the count of refused steps last. @pre alpha_sizes[k] is leg k's α count.
std::vector<ChainRow> DriveChain(const fs::path& dir, const std::vector<double>& times,
                                 const std::vector<std::size_t>& leg_of, const Vector& x0,
                                 const std::vector<std::size_t>& alpha_sizes,
                                 const ControlAffineModel& model, std::vector<double>* out,
                                 double* refused) {
  {
    std::ofstream in(dir / "in.bin", std::ios::binary | std::ios::trunc);
    const double count = static_cast<double>(times.size());
    PutDoubles(in, &count, 1);
    for (std::size_t s = 0; s < times.size(); ++s) {
      const double leg = static_cast<double>(leg_of[s]);
      PutDoubles(in, &times[s], 1);
      PutDoubles(in, &leg, 1);
    }
    PutDoubles(in, x0.data(), static_cast<std::size_t>(x0.size()));
  }
  char step[32];
  std::snprintf(step, sizeof step, "%.17g", kLoopStep);
  const std::string command = (dir / "driver").string() + " " + (dir / "in.bin").string() + " " +
                              (dir / "out.bin").string() + " " + step;
  EXPECT_EQ(Shell(command, dir / "run.log"), 0) << command;
  *out = ReadDoubles(dir / "out.bin");
  const auto n = static_cast<std::size_t>(model.state_size());
  const auto m = static_cast<std::size_t>(model.input_size());
  const auto nc = static_cast<std::size_t>(model.constrained_size());
  std::vector<ChainRow> rows;
  std::size_t at = 0;
  for (std::size_t s = 0; s < times.size(); ++s) {
    const std::size_t per_row = 4 + 2 * m + 2 * n + alpha_sizes[leg_of[s]] + 2 * nc;
    if (at + per_row > out->size()) break;
    const double* row = &(*out)[at];
    ChainRow r;
    r.status = row[0];
    r.u = row + 1;
    r.leg_at = row[1 + m];
    r.leg_state = row[2 + m];
    r.x = row + 3 + m;
    r.own_status = r.x[n];
    r.own_u = r.x + n + 1;
    r.alpha = r.own_u + m;
    r.lower = r.alpha + alpha_sizes[leg_of[s]];
    r.upper = r.lower + nc;
    r.xdot = r.upper + nc;
    rows.push_back(r);
    at += per_row;
  }
  EXPECT_EQ(rows.size(), times.size()) << "the driver's output is short";
  EXPECT_EQ(at + 1, out->size());
  *refused = out->empty() ? -1.0 : out->back();
  return rows;
}

// max |a − b| / max(1, ‖b‖∞) over the components of b.
double RelativeGap(const double* a, const Vector& b) {
  const double scale = std::max(1.0, b.cwiseAbs().maxCoeff());
  double gap = 0.0;
  for (Eigen::Index i = 0; i < b.size(); ++i) gap = std::max(gap, std::abs(a[i] - b[i]) / scale);
  return gap;
}

// A chained run is exported as a chain of its legs' funnels. Its C closed loop, through the
// chain's API (RK4, step <= kLoopStep), must pass the engine's verifier as the run itself (each
// leg in its own funnel, reach, stay, clear of the walls) and stay near the run's x (the run is
// integrated at rtol 1e-6); against the same chain re-simulated by the engine at rtol 1e-10, x,
// u and each leg's α (from 0 at its own start: the hand-over) must agree as closely as a
// one-funnel export's do (DoubleMatchesTheEngine's bounds). The chain's u is its leg's own,
// bit for bit, away from the switches.
void CloseTheChainInC(const std::shared_ptr<Problem>& problem, const SynthesisResult& result,
                      const std::string& name) {
  const RunResult& run = result.runs.front();
  ASSERT_GE(run.legs.size(), 2u);
  exporter::ExportOptions options;
  options.prefix = "g_";
  const std::string header = exporter::ExportC(*problem, exporter::ChooseRun(result, 0), options);

  const fs::path dir = WorkDir() / name;
  fs::create_directories(dir);
  Spit(dir / "g_controller.h", header);
  std::string main_code = kChainMain, cases;
  for (std::size_t k = 0; k < run.legs.size(); ++k) cases += ChainLegCase(k);
  main_code.replace(main_code.find("@LEGS@"), 6, cases);
  const Case c{name, "g_", problem, run, {}};
  Spit(dir / "driver.c", std::string(kDriverHead) + "#include \"g_controller.h\"\n" + Plant(c) +
                             main_code);
  const std::string build = std::string(FUNNELRAS_GCC) +
                            " -std=c99 -Wall -Wextra -Werror -pedantic -O2 -I" + dir.string() +
                            " " + (dir / "driver.c").string() + " -o " + (dir / "driver").string() +
                            " -lm";
  ASSERT_EQ(Shell(build, dir / "gcc.log"), 0) << build << "\n" << Slurp(dir / "gcc.log");

  const ControlAffineModel& model = problem->model();
  const auto n = static_cast<Eigen::Index>(model.state_size());
  const auto m = static_cast<Eigen::Index>(model.input_size());
  const auto nc = static_cast<Eigen::Index>(model.constrained_size());
  const Trajectory& tr = run.trajectory;
  std::vector<std::size_t> leg_of(tr.size(), 0), alpha_sizes;
  for (std::size_t k = 0; k < run.legs.size(); ++k) {
    for (std::size_t s = run.legs[k].first_sample; s <= run.legs[k].last_sample; ++s) leg_of[s] = k;
    alpha_sizes.push_back(static_cast<std::size_t>(tr.alpha[run.legs[k].first_sample].size()));
  }
  std::vector<double> out;
  double refused = 0.0;
  const std::vector<ChainRow> rows =
      DriveChain(dir, tr.t, leg_of, run.start, alpha_sizes, model, &out, &refused);
  ASSERT_EQ(rows.size(), tr.size());
  EXPECT_EQ(refused, 0.0) << "refused or stalled steps in the closed loop";

  Trajectory loop;
  double worst_x = 0.0, worst_alpha = 0.0;
  for (std::size_t s = 0; s < tr.size(); ++s) {
    const ChainRow& r = rows[s];
    const std::size_t k = leg_of[s];
    const auto na = static_cast<Eigen::Index>(alpha_sizes[k]);
    const bool last_of_leg = s == run.legs[k].last_sample && k + 1 < run.legs.size();
    // The chain answers for the leg whose [t_begin, t_switch) holds t: at a switch, the next.
    const std::size_t chain_leg = last_of_leg ? k + 1 : k;
    EXPECT_EQ(r.status, 0.0) << "sample " << s;
    EXPECT_EQ(r.own_status, 0.0) << "sample " << s;
    EXPECT_EQ(r.leg_at, static_cast<double>(chain_leg)) << "leg_at, sample " << s;
    // leg(state) is the leg step() reached: at a switch, when the driver's sum of steps lands
    // an ulp short of t_switch, the next step() enters the next leg.
    const bool at_switch = last_of_leg || (k > 0 && s == run.legs[k].first_sample);
    if (!(at_switch && r.leg_state + 1.0 == static_cast<double>(chain_leg))) {
      EXPECT_EQ(r.leg_state, static_cast<double>(chain_leg)) << "leg(state), sample " << s;
    }
    if (!last_of_leg) {
      for (Eigen::Index i = 0; i < m; ++i) EXPECT_EQ(r.u[i], r.own_u[i]) << "sample " << s;
    }
    worst_x = std::max(worst_x, (Eigen::Map<const Vector>(r.x, n) - tr.x[s]).cwiseAbs().maxCoeff());
    if (na > 0) {
      worst_alpha = std::max(
          worst_alpha, (Eigen::Map<const Vector>(r.alpha, na) - tr.alpha[s]).cwiseAbs().maxCoeff());
    }
    loop.t.push_back(tr.t[s]);
    loop.x.push_back(Eigen::Map<const Vector>(r.x, n));
    loop.u.push_back(Eigen::Map<const Vector>(r.own_u, m));
    loop.alpha.push_back(Eigen::Map<const Vector>(r.alpha, na));
    loop.lower.push_back(Eigen::Map<const Vector>(r.lower, nc));
    loop.upper.push_back(Eigen::Map<const Vector>(r.upper, nc));
    loop.xdot.push_back(Eigen::Map<const Vector>(r.xdot, n));
  }
  EXPECT_LE(worst_x, 1e-3);
  EXPECT_LE(worst_alpha, 1e-6);
  EXPECT_TRUE(problem->scenario().target.box.Contains(loop.x.back().head(nc)));
  RunResult c_run = run;
  c_run.trajectory = loop;
  const Verification v = Verify(*problem, c_run);
  EXPECT_TRUE(v.ok()) << (v.violations.empty() ? "" : v.violations.front());

  // Against the tight chain, at its own samples.
  std::vector<std::size_t> tight_leg;
  const Trajectory tight = TightChain(*problem, run, &tight_leg);
  const std::vector<ChainRow> close =
      DriveChain(dir, tight.t, tight_leg, run.start, alpha_sizes, model, &out, &refused);
  ASSERT_EQ(close.size(), tight.size());
  EXPECT_EQ(refused, 0.0) << "refused or stalled steps in the closed loop";
  std::vector<double> x_tight(run.legs.size(), 0.0), u_tight(run.legs.size(), 0.0),
      alpha_tight(run.legs.size(), 0.0), alpha_peak(run.legs.size(), 0.0);
  for (std::size_t s = 0; s < tight.size(); ++s) {
    const std::size_t k = tight_leg[s];
    const ChainRow& r = close[s];
    if (tight.alpha[s].size() > 0) alpha_peak[k] = std::max(alpha_peak[k], tight.alpha[s].maxCoeff());
    x_tight[k] = std::max(x_tight[k], (Eigen::Map<const Vector>(r.x, n) - tight.x[s]).cwiseAbs().maxCoeff());
    u_tight[k] = std::max(u_tight[k], RelativeGap(r.own_u, tight.u[s]));
    if (alpha_sizes[k] > 0) {
      alpha_tight[k] = std::max(alpha_tight[k], RelativeGap(r.alpha, tight.alpha[s]));
    }
  }
  std::size_t circumvents = 0;
  for (std::size_t k = 0; k < run.legs.size(); ++k) {
    circumvents += run.legs[k].circumvents.size();
    std::printf("%s leg %zu: %zu circumvent(s), %zu α (peak %.3g); against the engine at rtol "
                "1e-10: max |dx| %.3g, max |du|/max(1,|u|) %.3g, max |dα|/max(1,|α|) %.3g\n",
                name.c_str(), k, run.legs[k].circumvents.size(), alpha_sizes[k], alpha_peak[k],
                x_tight[k], u_tight[k], alpha_tight[k]);
    EXPECT_LE(x_tight[k], 1e-6) << "leg " << k;
    EXPECT_LE(u_tight[k], 1e-4) << "leg " << k;
    EXPECT_LE(alpha_tight[k], 1e-6) << "leg " << k;
  }
  std::printf("%s: %zu legs, %zu circumvent(s); the C loop from the run: max |dx| %.3g, max |dα| "
              "%.3g\n",
              name.c_str(), run.legs.size(), circumvents, worst_x, worst_alpha);
}

std::shared_ptr<Problem> GuidedMaze15() {
  nlohmann::json spec = codec::ParseJson(
      Slurp(fs::path(FUNNELRAS_EXAMPLES_DIR).parent_path() / "bench" / "maze-15.json"));
  spec["params"]["algorithm"]["strategy"] = "guided";
  return std::make_shared<Problem>(codec::ProblemFromJson(spec));
}

// bench/maze-15 guided: 18 legs, none with a circumvent (the guide's boxes are free).
TEST(ExportTest, GuidedRunIsAChainOfLegs) {
  const auto problem = GuidedMaze15();
  const SynthesisResult result = Synthesize(*problem);
  ASSERT_EQ(result.runs.front().status, RunStatus::kSuccess) << result.runs.front().reason;
  CloseTheChainInC(problem, result, "guided");
}

// Task 1 crossed by a chain of three legs built by hand, each needing circumvents, so each
// leg's α rises from 0 at its own start while the leg before it had its own.
TEST(ExportTest, ChainWithCircumventsHandsAlphaOver) {
  std::vector<Box> targets;
  const auto problem = std::make_shared<Problem>(Problem::Make(testing::Task1Chain(&targets)));
  const SynthesisResult result = testing::HandChain(problem->scenario(), targets);
  const RunResult& run = result.runs.front();
  ASSERT_EQ(run.status, RunStatus::kSuccess) << run.reason;
  for (std::size_t k = 0; k < run.legs.size(); ++k) {
    EXPECT_FALSE(run.legs[k].circumvents.empty()) << "leg " << k << " needs none: move its target";
  }
  CloseTheChainInC(problem, result, "chain");
}

}  // namespace
}  // namespace funnelras

namespace funnelras {
namespace {

// The pointers of a refusal, in order.
std::vector<std::string> Pointers(const ScenarioError& e) {
  std::vector<std::string> out;
  for (const FieldError& error : e.errors()) out.push_back(error.pointer);
  return out;
}

// What ChooseRun refuses in `document`, or nothing when it reads it.
std::vector<std::string> Refused(const nlohmann::json& document, const Problem& problem) {
  try {
    exporter::ChooseRun(document, problem, 0, "/result");
  } catch (const ScenarioError& e) {
    return Pointers(e);
  }
  return {};
}

// A guided run read back from a result document (--result, "result" in a request): each leg's
// X, target, ρ∞, start and circumvents keep every digit there, so the chain's header is the one
// exported from the synthesis itself, with the trajectory thinned to a few samples or not.
TEST(ExportTest, GuidedRunFromAResultDocumentIsTheSameHeader) {
  std::vector<Box> targets;
  const Problem chain = Problem::Make(testing::Task1Chain(&targets));
  const auto maze = GuidedMaze15();
  const std::vector<std::pair<const Problem*, SynthesisResult>> cases = {
      {maze.get(), Synthesize(*maze)}, {&chain, testing::HandChain(chain.scenario(), targets)}};
  for (const auto& [problem, result] : cases) {
    SCOPED_TRACE(problem->scenario().name);
    ASSERT_EQ(result.runs[0].status, RunStatus::kSuccess) << result.runs[0].reason;
    exporter::ExportOptions options;
    options.prefix = "chain_";
    const std::string expected = exporter::ExportC(*problem, exporter::ChooseRun(result, 0), options);
    codec::ResultJsonOptions few;
    few.max_samples = 3;
    for (const nlohmann::json& document :
         {codec::ResultToJson(problem->scenario(), result),
          nlohmann::json::parse(codec::WriteResultJson(problem->scenario(), result, few))}) {
      const exporter::ExportRun read = exporter::ChooseRun(document, *problem, 0);
      ASSERT_EQ(read.legs.size(), result.runs[0].legs.size());
      EXPECT_TRUE(exporter::ExportC(*problem, read, options) == expected);
    }
  }

  // Damaged legs: each problem named by its JSON pointer, the first leg's problem by its own.
  const SynthesisResult& result = cases[1].second;
  const nlohmann::json good = codec::ResultToJson(chain.scenario(), result);
  ASSERT_TRUE(Refused(good, chain).empty());
  const std::string legs = "/result/runs/0/legs";
  struct Damage {
    std::string path;  // under the run's legs
    nlohmann::json value;
    std::string pointer;  // expected, under legs
  };
  const std::vector<Damage> damages = {
      {"/2/t_switch", "soon", "/2/t_switch"},
      {"/1/t_begin", 1.0, "/1/t_begin"},
      {"/0/rho_inf", -0.05, "/0/rho_inf"},
      {"/1/start", nlohmann::json::array({1.0, 2.0}), "/1/start"},
      {"/0/start/1", nullptr, "/0/start/1"},
      {"/1/circumvents/0/side", "left", "/1/circumvents/0/side"},
      {"/0/target/lower/0", 4.5, "/0/target"},      // empty: the leg's own problem says so
      {"/1/state_space/upper/0", -1.0, "/1/state_space"},  // empty
      {"/2/target", good["runs"][0]["legs"][1]["target"], "/2/target"},  // not in T
      {"/1", 7, "/1"},
  };
  for (const Damage& d : damages) {
    SCOPED_TRACE(d.path);
    nlohmann::json broken = good;
    broken["runs"][0]["legs"][nlohmann::json::json_pointer(d.path)] = d.value;
    const std::vector<std::string> pointers = Refused(broken, chain);
    ASSERT_FALSE(pointers.empty()) << "read as exportable";
    EXPECT_EQ(pointers.front().rfind(legs + d.pointer, 0), 0u)
        << pointers.front() << " (of " << pointers.size() << ")";
  }
  nlohmann::json older = good;  // written before the legs held their start
  older["runs"][0]["legs"][1].erase("start");
  try {
    exporter::ChooseRun(older, chain, 0, "/result");
    ADD_FAILURE() << "a leg without its start was read";
  } catch (const ScenarioError& e) {
    ASSERT_EQ(e.errors().size(), 1u);
    EXPECT_EQ(e.errors()[0].pointer, legs + "/1/start");
    EXPECT_NE(e.errors()[0].message.find("synthesized again"), std::string::npos)
        << e.errors()[0].message;
  }
  nlohmann::json none = good;
  none["runs"][0]["legs"] = nlohmann::json::array();
  EXPECT_EQ(Refused(none, chain), std::vector<std::string>{legs});
}

}  // namespace
}  // namespace funnelras
