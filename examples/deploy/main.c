/* Closes the loop on the paper's omnidirectional robot with an exported controller and
 * prints the trajectory. The robot, x' = g(θ) u with
 * g(θ) = [[cos θ, sin θ, 0], [sin θ, −cos θ, 0], [0, 0, 1]], is simulated here by RK4 with
 * step doubling (local error at most TOL), the controller evaluated at every stage (the
 * continuous law) and α advanced by funnelras_step. A run-time monitor checks
 * funnelras_funnel_violated at every step, as a robot's safety monitor would.
 *
 * The paper's circumvent edges are steep (k = 0.001: about 4.5 k r = 7e-4 s wide, the robot
 * moving at thousands of units/s): a fixed step of 1e-5 s already leaves the funnel on the
 * first edge of paper-fig's run 0, so the simulation adapts its step. README.md says what
 * that means for a real robot's control period.
 *
 * Build (README.md beside this file): cmake -S examples/deploy -B build-deploy &&
 * cmake --build build-deploy && build-deploy/deploy
 * Exit status: 0 the robot stayed in its funnel and ended in the target, 1 otherwise. */
#include <stdio.h>

#include <controller.h> /* from FUNNELRAS_CONTROLLER_DIR (CMakeLists.txt) */

typedef funnelras_real real;

#ifndef TOL
#ifdef FUNNELRAS_FLOAT32
#define TOL 1e-5f /* local error of one step, relative to 1 + |x| */
#else
#define TOL 1e-10
#endif
#endif
#ifndef MAX_STEP
#define MAX_STEP 1e-3 /* s */
#endif
#ifndef PRINT_EVERY
#define PRINT_EVERY 0.05 /* s between printed samples */
#endif

/* The robot: x' = g(θ) u. */
static void robot(const real *x, const real *u, real *xdot) {
  const real c = FUNNELRAS_COS(x[2]), s = FUNNELRAS_SIN(x[2]);
  xdot[0] = c * u[0] + s * u[1];
  xdot[1] = s * u[0] - c * u[1];
  xdot[2] = u[2];
}

/* One RK4 step from (t, x) with the controller at each stage; α at t, t + h/2, t + h. */
static int rk4(const funnelras_state *a0, const funnelras_state *ah, const funnelras_state *a1,
               real t, real h, real *x) {
  real k1[3], k2[3], k3[3], k4[3], y[3], u[3];
  int i, bad = 0;
  bad |= funnelras_control(a0, t, x, u);
  robot(x, u, k1);
  for (i = 0; i < 3; ++i) y[i] = x[i] + h / 2 * k1[i];
  bad |= funnelras_control(ah, t + h / 2, y, u);
  robot(y, u, k2);
  for (i = 0; i < 3; ++i) y[i] = x[i] + h / 2 * k2[i];
  bad |= funnelras_control(ah, t + h / 2, y, u);
  robot(y, u, k3);
  for (i = 0; i < 3; ++i) y[i] = x[i] + h * k3[i];
  bad |= funnelras_control(a1, t + h, y, u);
  robot(y, u, k4);
  for (i = 0; i < 3; ++i) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  return bad;
}

/* Advances (t, x, α) by h: one RK4 step of h against two of h/2. Returns the error
 * estimate; x and s are advanced only when it is at most TOL. */
static real attempt(funnelras_state *s, real t, real h, real *x) {
  funnelras_state q1 = *s, q2, q3, q4;
  real full[3], two[3], error = 0;
  int i, bad = 0;
  bad |= funnelras_step(&q1, t, x, h / 4);
  q2 = q1;
  bad |= funnelras_step(&q2, t + h / 4, x, h / 4);
  q3 = q2;
  bad |= funnelras_step(&q3, t + h / 2, x, h / 4);
  q4 = q3;
  bad |= funnelras_step(&q4, t + 3 * h / 4, x, h / 4);
  for (i = 0; i < 3; ++i) full[i] = two[i] = x[i];
  bad |= rk4(s, &q2, &q4, t, h, full);
  bad |= rk4(s, &q1, &q2, t, h / 2, two);
  bad |= rk4(&q2, &q3, &q4, t + h / 2, h / 2, two);
  for (i = 0; i < 3; ++i) {
    const real d = two[i] - full[i];
    const real e = (d < 0 ? -d : d) / 15 / (1 + (two[i] < 0 ? -two[i] : two[i]));
    if (e > error) error = e;
  }
  if (bad) return (real)1e30; /* a stage left the funnel: the step was too long */
  if (error <= TOL) {
    for (i = 0; i < 3; ++i) x[i] = two[i];
    *s = q4;
  }
  return error;
}

int main(void) {
  funnelras_state s;
  real x[3], u[3] = {0, 0, 0}, lower[2], upper[2], t = 0, h = (real)MAX_STEP;
  long steps = 0, k, samples;
  int i, violations = 0, in_target;
  for (i = 0; i < 3; ++i) x[i] = funnelras_start[i];
  funnelras_init(&s);
  samples = (long)(funnelras_horizon / (real)PRINT_EVERY + (real)0.5);
  printf("# t x y theta u v omega lower_x upper_x lower_y upper_y\n");
  for (k = 0; k <= samples; ++k) {
    const real next = (real)k * (real)PRINT_EVERY;
    while (t < next) {
      const int last = t + h >= next;
      const real step = last ? next - t : h;
      const real error = attempt(&s, t, step, x);
      if (error > TOL && step < (real)1e-12) {
        printf("# stalled at t = %.9f: no step keeps the robot in its funnel\n", (double)t);
        return 1;
      }
      real factor = error > 0 ? (real)0.9 * FUNNELRAS_CBRT(FUNNELRAS_SQRT(TOL / error)) : 4;
      if (factor > 4) factor = 4;
      if (factor < (real)0.1) factor = (real)0.1;
      if (error <= TOL) {
        t = last ? next : t + step;
        ++steps;
        if (funnelras_funnel_violated(&s, t, x) != 0) ++violations;
      }
      h = step * factor;
      if (h > (real)MAX_STEP) h = (real)MAX_STEP;
    }
    funnelras_control(&s, t, x, u);
    funnelras_funnel(&s, t, lower, upper);
    printf("%.4f %.6f %.6f %.6f %.6g %.6g %.6g %.6f %.6f %.6f %.6f\n", (double)t, (double)x[0],
           (double)x[1], (double)x[2], (double)u[0], (double)u[1], (double)u[2],
           (double)lower[0], (double)upper[0], (double)lower[1], (double)upper[1]);
  }
  in_target = 1;
  for (i = 0; i < 2; ++i) {
    if (!(x[i] >= funnelras_target_lower[i] && x[i] <= funnelras_target_upper[i])) in_target = 0;
  }
  printf("# %ld steps: %s the funnel throughout; ends at (%.6f, %.6f), %s the target\n", steps,
         violations == 0 ? "inside" : "LEFT", (double)x[0], (double)x[1],
         in_target ? "inside" : "OUTSIDE");
  return violations == 0 && in_target ? 0 : 1;
}
