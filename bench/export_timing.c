/* Time per call of an exported controller (funnelras export): control(), funnel(),
 * funnel_violated() and step() at 4096 points spread over the run's horizon, x inside the
 * funnel, α from step(). Prints the median and the spread of REPEATS repetitions in ns per
 * call. Built and run by bench/export_bench.sh, with the header as controller.h. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "controller.h"

typedef funnelras_real real;
#define POINTS 4096
#define REPEATS 21

static real ts[POINTS], xs[POINTS][FUNNELRAS_STATE_SIZE];
static funnelras_state states[POINTS];
static volatile double sink;

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int compare(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* ns per call of `which` over every point, median and extremes of REPEATS. */
static void measure(const char *name, int which, int calls) {
  double runs[REPEATS];
  int r, k, c;
  for (r = 0; r < REPEATS; ++r) {
    double total = 0;
    const double start = now();
    for (c = 0; c < calls; ++c) {
      for (k = 0; k < POINTS; ++k) {
        real u[FUNNELRAS_INPUT_SIZE] = {0}, lo[FUNNELRAS_CONSTRAINED_SIZE], hi[FUNNELRAS_CONSTRAINED_SIZE];
        funnelras_state s;
        switch (which) {
          case 0:
            funnelras_control(&states[k], ts[k], xs[k], u);
            total += (double)u[0];
            break;
          case 1:
            funnelras_funnel(&states[k], ts[k], lo, hi);
            total += (double)lo[0];
            break;
          case 2:
            total += funnelras_funnel_violated(&states[k], ts[k], xs[k]);
            break;
          default:
            s = states[k];
            funnelras_step(&s, ts[k], xs[k], (real)1e-3);
            total += (double)s.alpha[0];
            break;
        }
      }
    }
    runs[r] = (now() - start) / ((double)calls * POINTS) * 1e9;
    sink = total;
  }
  qsort(runs, REPEATS, sizeof runs[0], compare);
  printf("%-16s median %8.1f ns/call (min %.1f, max %.1f; %d repetitions of %d calls)\n", name,
         runs[REPEATS / 2], runs[0], runs[REPEATS - 1], REPEATS, calls * POINTS);
}

int main(void) {
  funnelras_state s;
  int k, i;
  const real dt = funnelras_horizon / POINTS;
  funnelras_init(&s);
  for (k = 0; k < POINTS; ++k) {
    real lo[FUNNELRAS_CONSTRAINED_SIZE], hi[FUNNELRAS_CONSTRAINED_SIZE];
    ts[k] = (real)k * dt;
    states[k] = s;
    funnelras_funnel(&s, ts[k], lo, hi);
    for (i = 0; i < FUNNELRAS_STATE_SIZE; ++i) xs[k][i] = funnelras_start[i];
    for (i = 0; i < FUNNELRAS_CONSTRAINED_SIZE; ++i) {
      xs[k][funnelras_constrained[i]] = lo[i] + (real)0.3 * (hi[i] - lo[i]);
    }
    funnelras_step(&s, ts[k], xs[k], dt);
  }
  printf("%d circumvents, %d alpha, %s\n", FUNNELRAS_CIRCUMVENT_COUNT, FUNNELRAS_ALPHA_SIZE,
         sizeof(real) == 4 ? "float" : "double");
  measure("control", 0, 50);
  measure("funnel", 1, 50);
  measure("funnel_violated", 2, 50);
  measure("step(1 ms)", 3, 2);
  return 0;
}
