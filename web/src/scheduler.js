// Synthesis requests: at most one in flight, the newest edit wins. A request that is still out
// after SLOW_MS when a newer edit supersedes it is aborted and the newest edit sent at once: the
// page does not wait for stale answers (the server stops the work of a closed connection). A
// request sent during a drag is kept until the release (then superseded at once if it is stale), so a
// slow scenario costs a few requests a drag, not one a pointer move. A request out for SLOW_MS
// shows the drawn result as pending (results.js: faded, "synthesizing…").
// The answer is asked for as a stream (application/x-ndjson, README "Streaming"): each run is
// drawn as its line arrives, the runs still to come shown pending; and sampled for what the page
// draws: about a sample a pixel of the plots, the path within half a pixel of the arena.
// Each edit's request has a budget of QUICK_MS (?budget_ms), so that every edit is answered within
// about a second; when that answer was cut short by it (runs stopped, the warning names
// budget_ms), the same version is asked for again with the server's whole budget, the quick
// answer drawn (faded, pending) meanwhile.
// Every request names the page's session (FunnelRAS-Session, one per page load): the server stops
// the stale request's synthesis the moment the newer one arrives, instead of when it sees the
// aborted connection close, so the two do not share the cores.
import { state, probe } from './state.js';
import { setStatus } from './status.js';
import { onResult, onProblem, onRunArrived, setPending } from './results.js';
import { arena } from './views.js';

const STREAM = 'application/x-ndjson';

const SESSION = [...crypto.getRandomValues(new Uint8Array(16))].map((b) => b.toString(16).padStart(2, '0')).join('');
probe.session = SESSION;

const SLOW_MS = 150;
const QUICK_MS = 800;
probe.quickBudgetMs = QUICK_MS;  // read at each request: a test may set it (to the server's budget: no second request)
let current = null;        // the request in flight: { controller, version, sentAt, drag, refine, cut }
let pending = false;       // an edit came after it was sent
let slowTimer = 0, supersedeTimer = 0;

export function scheduleSynthesis() {
  if (!current) { send(); return; }
  pending = true;
  supersede();
}
// A drag or slide ended: its last state supersedes the request sent during it at once (no edit
// follows it that could supersede it in turn, and waiting out the stale answer would add up to
// a round trip to the drag's).
export function editEnded() { supersede(true); }

function supersede(now = false) {
  clearTimeout(supersedeTimer);
  if (!current || !pending) return;
  const age = performance.now() - current.sentAt;
  if (!now && age < SLOW_MS) { supersedeTimer = setTimeout(supersede, SLOW_MS - age); return; }
  if (current.drag && current.drag === state.editBase) return;  // sent during this drag: wait for the release
  const old = current;
  close(old);
  probe.aborted++;
  old.controller.abort();
  send();
}

// `refine`: the version drawn already, asked for again with the server's whole budget.
function send(refine = false) {
  pending = false;
  const req = { controller: new AbortController(), version: state.version, sentAt: performance.now(), drag: state.editBase, refine, cut: false };
  current = req;
  probe.lastSentAt = req.sentAt;
  probe.inFlight = true;
  if (refine) probe.refinements++; else probe.requests++;
  probe.openRequests++;
  probe.maxInFlight = Math.max(probe.maxInFlight, probe.openRequests);
  clearTimeout(slowTimer);
  slowTimer = setTimeout(() => setPending(true, !refine), SLOW_MS);
  run(req, JSON.stringify(state.scenario));
}

// Whether an answer was cut short by the quick budget the request asked for (not by the server's
// own, which a second request would only hit again).
const cutByQuickBudget = (result) => Boolean(result && result.stopped &&
  (result.warnings || []).some((w) => w.includes('(budget_ms)')));

// The sampling the views can show: about a sample a pixel of the widest time plot (half the
// window when none is shown), rounded up to 256 (200 to 2000, the server's default and bound),
// and the drawn path within half a pixel of the arena's scale, rounded down to a power of 2.
// Rounded, so the same design in the same layout is sent the same samples (an undo redraws what
// was drawn), whatever a plot's few pixels of layout.
export function samplingQuery(refine = false) {
  const widths = [...document.querySelectorAll('.views .plot')].map((e) => e.clientWidth || 0).filter((w) => w > 0);
  const px = widths.length ? Math.max(...widths) : window.innerWidth / 2;
  const q = new URLSearchParams({ max_samples: String(Math.min(2000, Math.max(200, Math.ceil(px / 256) * 256))) });
  const s = arena && arena.view && arena.view.s;
  if (s > 0 && Number.isFinite(s)) q.set('tolerance', String(2 ** Math.floor(Math.log2(0.5 / s))));
  if (!refine) q.set('budget_ms', String(probe.quickBudgetMs));
  return q.toString();
}

async function run(req, body) {
  try {
    const res = await fetch(`/api/v1/synthesize?${samplingQuery(req.refine)}`, { method: 'POST',
      headers: { 'Content-Type': 'application/json', Accept: STREAM, 'FunnelRAS-Session': SESSION }, body, signal: req.controller.signal });
    if (res.ok && (res.headers.get('Content-Type') || '').startsWith(STREAM)) { await readStream(res, req); return; }
    const text = await res.text();
    if (req !== current) return;
    let json = null;
    try { json = JSON.parse(text); } catch { /* not JSON */ }
    const rtt = performance.now() - req.sentAt;
    if (res.ok && json && json.runs) answered(req, json, rtt);
    else onProblem(json, res.status, text, req.version);
  } catch (err) {
    if (req === current) setStatus(`synthesis request failed: ${err.message}`, true);
    // else: aborted because a newer edit superseded it; not an error
  } finally {
    if (req === current) {
      close(req);
      if (pending || state.version !== req.version) send();
      else if (req.cut) send(true);
      else { clearTimeout(slowTimer); setPending(false); }
    }
  }
}

// The lines of a streamed answer: the head, a line a run (drawn as it comes), the end (the whole
// result: head.result's members, the runs, end's members) or a problem that cut it short.
async function readStream(res, req) {
  const reader = res.body.getReader();
  const decoder = new TextDecoder();
  let buffer = '', result = null, done = false;
  const line = (text) => {
    if (!text || req !== current) return;
    const msg = JSON.parse(text);
    if (msg.format) {
      result = { ...msg.result, runs: new Array(msg.runs).fill(null) };
    } else if (msg.run && result) {
      result.runs[msg.index] = msg.run;
      onRunArrived(result, msg.index, req.version, req.sentAt);
    } else if (msg.end && result) {
      done = true;
      answered(req, { ...result, ...msg.end }, performance.now() - req.sentAt);
    } else if (msg.problem) {
      done = true;
      onProblem(msg.problem, msg.problem.status, text, req.version);
    }
  };
  for (;;) {
    const { value, done: over } = await reader.read();
    buffer += decoder.decode(value || new Uint8Array(), { stream: !over });
    let nl;
    while ((nl = buffer.indexOf('\n')) >= 0) { line(buffer.slice(0, nl)); buffer = buffer.slice(nl + 1); }
    if (over) break;
  }
  line(buffer);
  if (!done && req === current) throw new Error('the answer was cut short');
}

function answered(req, result, rtt) {
  req.cut = !req.refine && cutByQuickBudget(result);
  // Answered: the fade's timer is done with, though the stream may close a little later (under
  // load, once more than the timer's 150 ms after its end line, and the drawn answer faded).
  if (!req.cut) clearTimeout(slowTimer);
  onResult(result, req.version, rtt, req.cut ? probe.quickBudgetMs : 0);
}

function close(req) {
  if (current === req) current = null;
  probe.openRequests--;
  probe.inFlight = false;
}
