// Synthesis requests: at most one in flight, the newest edit wins. A request that is still out
// after SLOW_MS when a newer edit supersedes it is aborted and the newest edit sent at once: the
// page does not wait for stale answers. A request sent during a drag is kept until the release
// (then superseded if it is stale), so a slow scenario costs a few requests a drag, not one a
// pointer move (the server does not stop work on a closed connection). A request out for
// SLOW_MS shows the drawn result as pending (results.js: faded, "synthesizing…").
import { state, probe } from './state.js';
import { setStatus } from './status.js';
import { onResult, onProblem, setPending } from './results.js';

const SLOW_MS = 150;
let current = null;        // the request in flight: { controller, version, sentAt, drag }
let pending = false;       // an edit came after it was sent
let slowTimer = 0, supersedeTimer = 0;

export function scheduleSynthesis() {
  if (!current) { send(); return; }
  pending = true;
  supersede();
}
// A drag or slide ended: its last state may supersede the request sent during it.
export function editEnded() { supersede(); }

function supersede() {
  clearTimeout(supersedeTimer);
  if (!current || !pending) return;
  const age = performance.now() - current.sentAt;
  if (age < SLOW_MS) { supersedeTimer = setTimeout(supersede, SLOW_MS - age); return; }
  if (current.drag && current.drag === state.editBase) return;  // sent during this drag: wait for the release
  const old = current;
  close(old);
  probe.aborted++;
  old.controller.abort();
  send();
}

function send() {
  pending = false;
  const req = { controller: new AbortController(), version: state.version, sentAt: performance.now(), drag: state.editBase };
  current = req;
  probe.inFlight = true;
  probe.requests++;
  probe.openRequests++;
  probe.maxInFlight = Math.max(probe.maxInFlight, probe.openRequests);
  clearTimeout(slowTimer);
  slowTimer = setTimeout(() => setPending(true), SLOW_MS);
  run(req, JSON.stringify(state.scenario));
}

async function run(req, body) {
  try {
    const res = await fetch('/api/v1/synthesize', { method: 'POST', headers: { 'Content-Type': 'application/json' }, body,
      signal: req.controller.signal });
    const text = await res.text();
    if (req !== current) return;
    let json = null;
    try { json = JSON.parse(text); } catch { /* not JSON */ }
    const rtt = performance.now() - req.sentAt;
    if (res.ok && json && json.runs) onResult(json, req.version, rtt);
    else onProblem(json, res.status, text, req.version);
  } catch (err) {
    if (req === current) setStatus(`synthesis request failed: ${err.message}`, true);
    // else: aborted because a newer edit superseded it; not an error
  } finally {
    if (req === current) {
      close(req);
      if (pending || state.version !== req.version) send();
      else { clearTimeout(slowTimer); setPending(false); }
    }
  }
}

function close(req) {
  if (current === req) current = null;
  probe.openRequests--;
  probe.inFlight = false;
}
