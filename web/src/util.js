export const $ = (id) => document.getElementById(id);
export const clone = (v) => JSON.parse(JSON.stringify(v));

export const COLORS = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#8c564b', '#e377c2', '#bcbd22', '#7f7f7f'];

// Linear interpolation of rows xs (array of arrays) at time t; clamps to the ends.
export function sampleAt(ts, xs, t) {
  const n = ts.length;
  if (!n) return null;
  if (t <= ts[0]) return xs[0];
  if (t >= ts[n - 1]) return xs[n - 1];
  let lo = 0, hi = n - 1;
  while (hi - lo > 1) { const m = (lo + hi) >> 1; if (ts[m] <= t) lo = m; else hi = m; }
  const a = (t - ts[lo]) / (ts[hi] - ts[lo] || 1);
  return xs[lo].map((v, i) => v + a * (xs[hi][i] - v));
}

// The smallest of 1, 2 or 5 times a power of ten that is at least x.
export function niceStep(x) {
  const p = Math.pow(10, Math.floor(Math.log10(x)));
  return [1, 2, 5, 10].map((m) => m * p).find((v) => v >= x * (1 - 1e-9));
}
// About `count` round values in [lo, hi] (a nice step apart), each with its label.
export function ticks(lo, hi, count) {
  const step = niceStep((hi - lo) / count || 1);
  const digits = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
  const out = [];
  for (let i = Math.ceil(lo / step - 1e-9); i * step <= hi + step * 1e-9; i++) out.push({ v: i * step, label: String(+(i * step).toFixed(digits)) });
  return out;
}

export function download(name, data, type) {
  const blob = data instanceof Blob ? data : new Blob([data], { type });
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url; a.download = name;
  document.body.appendChild(a); a.click(); a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

export function fmt(v, d = 3) {
  if (v === null || v === undefined) return '—';
  if (typeof v !== 'number') return String(v);
  if (Math.abs(v) >= 1000) return v.toFixed(0);
  return String(Number(v.toPrecision(d)));
}

// UTF-8 safe base64url of a string and back.
export function b64encode(s) {
  const bytes = new TextEncoder().encode(s);
  let bin = '';
  for (const b of bytes) bin += String.fromCharCode(b);
  return btoa(bin).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
}
export function b64decode(s) {
  const b = s.replace(/-/g, '+').replace(/_/g, '/');
  const bin = atob(b + '==='.slice((b.length + 3) % 4));
  return new TextDecoder('utf-8', { fatal: true }).decode(Uint8Array.from(bin, (c) => c.charCodeAt(0)));
}

// Why a parsed JSON value cannot be opened as a scenario (the page draws its state space and
// target before the server checks the rest), or '' when it can.
export function notAScenario(sc) {
  const box = (b) => Boolean(b && Array.isArray(b.lower) && Array.isArray(b.upper));
  if (!sc || typeof sc !== 'object' || Array.isArray(sc)) return 'not a funnel-ras/1 scenario (not a JSON object)';
  if (!box(sc.state_space)) return 'not a funnel-ras/1 scenario (no state_space)';
  if (!box(sc.target)) return 'not a funnel-ras/1 scenario (no target)';
  return '';
}

// The README references in the server's messages ('README, "The paper's errata", Erratum 3'),
// each a link to that section of the help page, which renders the README.
const README_REF = /README, "([^"]+)"(?:, Erratum (\d+))?/g;
export function helpHref(section, erratum) {
  const q = new URLSearchParams({ section });
  if (erratum) q.set('erratum', erratum);
  return `help.html?${q}`;
}
// Sets el's text to `text`, with each README reference a link opening the help page.
export function setTextWithLinks(el, text) {
  el.textContent = '';
  let at = 0;
  for (const m of text.matchAll(README_REF)) {
    el.append(text.slice(at, m.index));
    const a = document.createElement('a');
    a.href = helpHref(m[1], m[2]);
    a.target = '_blank';
    a.rel = 'noopener';
    a.className = 'readme-ref';
    a.textContent = m[0];
    el.append(a);
    at = m.index + m[0].length;
  }
  el.append(text.slice(at));
}
