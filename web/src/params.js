// The scenario's `params`: groups, defaults (the paper's, README), units and meanings.
// scale: 'log' for values that span decades; integer: whole numbers only.
export const PARAM_GROUPS = [
  { group: 'verify', title: 'Verdict', fields: [
    { name: 'clearance', label: 'clearance', def: 0.005, defText: '0.001 × the longest side',
      defFrom: (scenario) => 0.001 * longestSide(scenario), min: 0, max: 0.5, step: 0.001, unit: 'state units',
      help: 'the smallest gap a success must keep from every obstacle and from the state-space faces, on the continuous trajectory (a touch is a hit). Default: 0.001 of the state space\'s longest side' },
  ] },
  { group: 'robot', title: 'Robot', fields: [
    { name: 'radius', label: 'radius', def: 0.0, min: 0, max: 1, step: 0.01, unit: 'state units',
      help: 'the robot as a disc: obstacles grow and the state-space faces move in by this much (0: a point, as in the paper)' },
  ] },
  { group: 'funnel', title: 'Funnel', fields: [
    { name: 'rho0', label: 'ρ₀', def: 1.0, min: 0.05, max: 1, step: 0.01, unit: 'fraction of the box',
      help: 'initial funnel width ρ(0), relative to the state-space box (1 = the whole box; at most 1)' },
    { name: 'rho_inf', label: 'ρ∞', def: 0.05, min: 0.001, max: 0.2, step: 0.001, scale: 'log', unit: 'fraction of the box',
      help: 'final funnel width; must be small enough that the funnel ends inside the target' },
    { name: 'decay', label: 'decay l', def: 0.7, min: 0.05, max: 5, step: 0.01, unit: '1/s',
      help: 'exponential decay rate of ρ(t) = (ρ₀ − ρ∞) e^(−l t) + ρ∞' },
  ] },
  { group: 'controller', title: 'Controller', fields: [
    { name: 'gain', label: 'gain k̂', def: 1.0, min: 0.05, max: 20, step: 0.01, scale: 'log', unit: 'state units²/s',
      help: 'feedback gain k̂ of the funnel controller v = k̂ ξ̂ ε̂ − ½ γ̇_d ê' },
    { name: 'input_limit', label: 'input limit', def: 0, min: 0, max: 2000, step: 1, unit: 'input units',
      help: 'largest |u_k| the actuators allow (0: no limit). Synthesis raises the circumvent smoothness k (×4 up to 1) and the margin δt (×2 up to 8×) until the largest input is under it, or says it cannot' },
  ] },
  { group: 'circumvent', title: 'Circumvent', fields: [
    { name: 'smoothness', label: 'smoothness k', def: 0.001, min: 0.0001, max: 1, step: 0.0001, scale: 'log', unit: 'dimensionless',
      help: 'bump shape: small k gives a nearly rectangular bump with steep edges (≈ 4.5 k r s) and large inputs' },
    { name: 'margin_height', label: 'margin δB', def: 0.0, min: 0, max: 1, step: 0.01, unit: 'state units',
      help: 'extra height of the circumvent beyond the obstacle' },
    { name: 'margin_time', label: 'margin δt', def: 0.1, min: 0, max: 1, step: 0.01, unit: 's',
      help: 'time margin added on both sides of the hit window' },
  ] },
  { group: 'adaptation', title: 'Adaptation', fields: [
    { name: 'mu', label: 'μ', def: 0.1, min: 0.001, max: 3, step: 0.001, scale: 'log', unit: 'state units',
      help: 'how far the adaptive funnel opens beyond the obstacle; must be smaller than the widest gap beside it (Erratum 3)' },
    { name: 'kappa', label: 'κ', def: 0.3, min: 0.01, max: 5, step: 0.01, unit: '1/s',
      help: 'decay rate of the adaptive term α' },
    { name: 'theta0', label: 'θ₀', def: 0.1, min: 0.001, max: 2, step: 0.001, scale: 'log', unit: 'state units²/s',
      help: 'gain of the adaptive law α̇ = θ/(ψ + α) − κ α' },
    { name: 'sign_sharpness', label: 'sign sharpness', def: 20.0, min: 1, max: 200, step: 0.5, scale: 'log', unit: '1/state unit',
      help: 'sharpness s of sign ψ ≈ tanh(s ψ) (Erratum 6)' },
  ] },
  { group: 'smooth_max', title: 'Smooth max', fields: [
    { name: 'nu', label: 'ν', def: 50.0, min: 1, max: 500, step: 0.5, scale: 'log', unit: '1/state unit',
      help: 'sharpness of the smooth max / min (log-sum-exp); smax(a,a) = a + ln2/ν' },
  ] },
  { group: 'algorithm', title: 'Algorithm', fields: [
    { name: 'strategy', label: 'strategy', def: 'paper', options: ['paper', 'projection', 'search'], unit: '',
      help: 'how Algorithm 1 picks each circumvent. paper: first-entry component, side forced for walls and random otherwise; projection: deterministic windows while the other components are inside the obstacle\'s projection, merged per obstacle (the paper\'s rule if that fails); search: best-first search over both' },
    { name: 'max_iterations', label: 'max iterations', def: 50, min: 1, max: 200, step: 1, integer: true, unit: 'iterations',
      help: 'iteration cap of Algorithm 1 per attempt' },
    { name: 'restarts', label: 'restarts', def: 10, min: 0, max: 50, step: 1, integer: true, unit: 'attempts',
      help: 'fresh attempts (new random sides) after a failed one' },
    { name: 'seed', label: 'seed', def: 1, min: 0, max: 1000, step: 1, integer: true, unit: '',
      help: 'random seed: the same seed gives the same answer' },
    { name: 'horizon', label: 'horizon', def: 20.0, min: 1, max: 100, step: 0.5, unit: 's',
      help: 'simulation horizon' },
  ] },
];

// Slider position (0..1000) <-> value.
function longestSide(scenario) {
  const x = scenario && scenario.state_space;
  if (!x || !Array.isArray(x.lower) || !Array.isArray(x.upper)) return 5;
  return Math.max(...x.upper.map((u, i) => u - x.lower[i]));
}

// A field's default for this scenario: most are constants, the clearance scales with the arena.
export function defaultOf(f, scenario) {
  return f.defFrom ? Number(f.defFrom(scenario).toPrecision(6)) : f.def;
}

export function toSlider(f, v) {
  const lo = f.min, hi = f.max;
  const c = Math.min(hi, Math.max(lo, v));
  if (f.scale === 'log') return Math.round(1000 * Math.log(c / lo) / Math.log(hi / lo));
  return Math.round(1000 * (c - lo) / (hi - lo));
}
export function fromSlider(f, s) {
  const p = s / 1000;
  let v = f.scale === 'log' ? f.min * Math.pow(f.max / f.min, p) : f.min + p * (f.max - f.min);
  if (f.integer) return Math.round(v);
  const digits = Math.max(0, -Math.floor(Math.log10(Math.abs(v) || 1)) + 2);
  return Number(v.toFixed(Math.min(6, digits)));
}
