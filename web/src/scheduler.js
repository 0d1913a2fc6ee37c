// Synthesis requests: at most one in flight, the newest edit wins.
import { state, probe } from './state.js';
import { $ } from './util.js';
import { setStatus } from './status.js';
import { onResult, onProblem } from './results.js';

let inFlight = false, pending = false, spinnerTimer = 0;
export function scheduleSynthesis() {
  if (inFlight) { pending = true; return; }
  runSynthesis();
}
async function runSynthesis() {
  inFlight = true; probe.inFlight = true; pending = false;
  const version = state.version;
  const body = JSON.stringify(state.scenario);
  clearTimeout(spinnerTimer);
  spinnerTimer = setTimeout(() => { $('spinner').hidden = false; }, 150);
  const t0 = performance.now();
  probe.requests++;
  probe.openRequests++;
  probe.maxInFlight = Math.max(probe.maxInFlight, probe.openRequests);
  try {
    const res = await fetch('/api/v1/synthesize', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body });
    const text = await res.text();
    let json = null;
    try { json = JSON.parse(text); } catch { /* not JSON */ }
    const rtt = performance.now() - t0;
    if (res.ok && json && json.runs) onResult(json, version, rtt);
    else onProblem(json, res.status, text, version);
  } catch (err) {
    setStatus(`synthesis request failed: ${err.message}`, true);
  } finally {
    probe.openRequests--;
    inFlight = false; probe.inFlight = false;
    if (pending || state.version !== version) runSynthesis();
    else { clearTimeout(spinnerTimer); $('spinner').hidden = true; }
  }
}
