// Background jobs on the server (POST /api/v1/map, /api/v1/robustness): post the body, poll the
// job's URL, fetch its result. `current` is the caller's handle: { url, cancelled }; setting
// `cancelled` stops the polling (cancelJob also tells the server).
const POLL_MS = 250;

function problemText(body, status) {
  const e = (body.errors || [])[0];
  return e ? `${e.pointer ? e.pointer + ': ' : ''}${e.message}` : body.detail || `HTTP ${status}`;
}

/// Posts `body` to `route` and polls the job, calling progress(state) while it runs. Resolves
/// to { state, result } once it is done or cancelled on the server, to null when `current` was
/// cancelled here; rejects with the server's words when it refuses the body or the job fails.
export async function runJob(route, body, current, progress) {
  const res = await fetch(route, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
  const answer = await res.json();
  if (res.status !== 202) throw new Error(problemText(answer, res.status));
  current.url = answer.url;
  while (!current.cancelled) {
    const poll = await fetch(current.url);
    if (!poll.ok) throw new Error(`the job answered HTTP ${poll.status}`);
    const s = await poll.json();
    if (s.state === 'failed') throw new Error(s.error || 'the job failed');
    if (s.state === 'done' || s.state === 'cancelled') {
      return { state: s.state, result: await (await fetch(s.result_url)).json() };
    }
    progress(s);
    await new Promise((r) => setTimeout(r, POLL_MS));
  }
  return null;
}

/// Stops polling `current` and asks the server to cancel its job (what is done is kept there).
export async function cancelJob(current) {
  if (!current) return;
  current.cancelled = true;
  if (current.url) await fetch(`${current.url}/cancel`, { method: 'POST' }).catch(() => {});
}

/// " (about N s left)" from a job's state, or nothing.
export const etaText = (s) => (s.eta_s != null ? `, about ${Math.ceil(s.eta_s)} s left` : '');
