// Each iteration's closed loop for the iteration inspector (POST /api/v1/iterations): a result
// keeps only the last iteration's trajectory, so the server runs the one start again, keeping
// every iteration's, and answers them beside the log. Asked once per run of the drawn result,
// only while that result is the newest design's (the scenario sent is the one it answers).
import { state, probe } from './state.js';

let version = -1;
const answers = new Map();  // run index -> { loading } | { data, mismatch } | { error }

// The answer for `run` of the drawn result, asking for it when it has not been; `onAnswer` is
// called once it comes. Null while the drawn result is not the newest design's.
export function iterationsOf(run, onAnswer) {
  if (!state.result || state.result.partial || state.resultVersion !== state.version) return null;
  if (version !== state.version) { answers.clear(); version = state.version; }
  if (!answers.has(run)) ask(run, state.version, onAnswer);
  return answers.get(run);
}

async function ask(run, asked, onAnswer) {
  answers.set(run, { loading: true });
  probe.iterationRequests = (probe.iterationRequests || 0) + 1;
  let answer;
  try {
    const res = await fetch('/api/v1/iterations', {
      method: 'POST', headers: { 'Content-Type': 'application/json' },
      body: JSON.stringify({ scenario: state.scenario, run }),
    });
    const body = await res.json();
    answer = res.ok ? { data: body, mismatch: mismatchOf(body, state.result.runs[run]) }
      : { error: `${res.status}: ${(body.errors || []).map((e) => `${e.pointer} ${e.message}`).join('; ') || body.detail}` };
  } catch (err) { answer = { error: err.message }; }
  if (version !== asked) return;  // the design changed meanwhile: another result's answer
  answers.set(run, answer);
  onAnswer();
}

// Where the run again differs from the result's log (it should not: synthesis is
// deterministic), in words; '' when it agrees entry by entry.
function mismatchOf(data, run) {
  const log = (run && run.log) || [], its = data.iterations;
  if (its.length !== log.length) return `the run again has ${its.length} log entries, the result ${log.length}`;
  const k = its.findIndex((e, i) => e.outcome !== log[i].outcome || e.attempt !== log[i].attempt);
  return k < 0 ? '' : `entry ${k + 1} differs: "${its[k].outcome}" against the result's "${log[k].outcome}"`;
}
