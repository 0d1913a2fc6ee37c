// The iteration inspector, on while the Iterations tab is shown: step through the chosen run's
// log of Algorithm 1 (◀ ▶, the slider, [ and ]) and see that iteration's trajectory and funnel,
// with the circumvent it added (its obstacle, side and window), in the arena and the funnel
// plots here, the final result dimmed behind. Another tab restores the normal view.
import { state, tMax } from '../state.js';
import { $, fmt } from '../util.js';
import { arena } from '../views.js';
import { Plots } from '../plots.js';
import { iterationsOf } from '../inspector.js';

let parts = null, plots = null, plotted = '';

// The panel's fixed parts, made once (the slider keeps its focus and drag while stepping).
function build(box) {
  box.innerHTML = '';
  const make = (tag, attrs, parent) => { const e = document.createElement(tag); Object.assign(e, attrs); parent.appendChild(e); return e; };
  const nav = make('div', { className: 'iter-nav' }, box);
  const prev = make('button', { type: 'button', id: 'iter-prev', textContent: '◀', title: 'previous iteration ([)' }, nav);
  const slider = make('input', { type: 'range', id: 'iter-slider', min: 0, max: 0, step: 1, value: 0 }, nav);
  slider.setAttribute('aria-label', 'Iteration shown');
  const next = make('button', { type: 'button', id: 'iter-next', textContent: '▶', title: 'next iteration (])' }, nav);
  const label = make('span', { id: 'iter-label', className: 'iter-label' }, nav);
  const back = make('button', { type: 'button', id: 'iter-leave', className: 'small', textContent: 'back to the result', title: 'leave the inspector (the Funnels tab)' }, nav);
  const detail = make('p', { id: 'iter-detail', className: 'iter-detail' }, box);
  const body = make('div', { className: 'iter-body' }, box);
  const funnels = make('div', { className: 'iter-plots plots', id: 'iter-plots' }, body);
  const inputs = make('div', { hidden: true }, body);
  const table = make('div', { className: 'iter-table' }, body);
  prev.addEventListener('click', () => stepIteration(-1));
  next.addEventListener('click', () => stepIteration(1));
  slider.addEventListener('input', () => { state.iter = Number(slider.value); refresh(); });
  back.addEventListener('click', () => $('tab-funnels').click());
  plots = new Plots(funnels, inputs);
  plotted = '';
  return { prev, slider, next, label, detail, table };
}

// One entry back or on (clamped), as ◀ ▶ and the keys do.
export function stepIteration(d) {
  const run = state.result && state.result.runs[state.run];
  const n = run && run.log ? run.log.length : 0;
  if (!n) return;
  state.iter = Math.max(0, Math.min(n - 1, state.iter + d));
  refresh();
}
function refresh() { renderIterations(); arena.render(); }

// The circumvents of the final attempt, in the order the log added them (earlier attempts'
// circumvents are not in the result).
function addedBy(run, log) {
  const lastAttempt = Math.max(...log.map((e) => e.attempt || 0));
  let ci = 0;
  return log.map((e) => ((e.attempt || 0) === lastAttempt && /^added/.test(e.outcome || '') ? (run.circumvents || [])[ci++] : null));
}

// What an iteration chose, in words.
function choiceWords(choice) {
  if (!choice) return 'no circumvent chosen';
  const x = `x${choice.dim + 1}`;
  return `a circumvent on ${x}, ${choice.side} side (its ${choice.side} bound moved past the obstacle: the path passes ${choice.side === 'lower' ? 'above' : 'below'} it in ${x}) — ${choice.why}`;
}

export function renderIterations() {
  const box = $('iterations');
  if (!parts || !box.contains(parts.slider)) parts = build(box);
  const run = state.result && state.result.runs[state.run];
  const log = (run && run.log) || [];
  const inspecting = state.tab === 'iterations';
  arena.inspect = null;
  state.iter = Math.min(state.iter, Math.max(0, log.length - 1));
  const { prev, slider, next, label, detail, table } = parts;
  slider.max = String(Math.max(0, log.length - 1)); slider.value = String(state.iter);
  slider.disabled = log.length < 2;
  prev.disabled = state.iter <= 0; next.disabled = state.iter >= log.length - 1;
  if (!run) { label.textContent = 'no result yet'; detail.textContent = ''; table.innerHTML = ''; showPlots(null); return; }
  if (!log.length) {
    label.textContent = `run T${state.run + 1}: ${run.status}; the log is empty (no obstacle was hit)`;
    detail.textContent = ''; table.innerHTML = ''; showPlots(null);
    return;
  }
  label.textContent = `iteration ${state.iter + 1} of ${log.length} · run T${state.run + 1}: ${run.status}, ` +
    `${run.iterations} circumvent(s) in its controller, ${run.attempts} attempt(s)`;
  const cur = log[state.iter], c = addedBy(run, log)[state.iter];
  const answer = inspecting ? iterationsOf(state.run, refresh) : null;
  const loops = answer && answer.data ? answer.data.iterations : null;
  const loop = loops && loops[state.iter];
  const window = c ? [c.center - c.radius, c.center + c.radius] : cur.hit ? [cur.hit.t_enter, cur.hit.t_exit] : null;
  const news = answer === null && inspecting ? 'waiting for the result of the last edit'
    : !answer ? '' : answer.loading ? 'running this start again to get each iteration\'s closed loop…'
      : answer.error ? `each iteration's closed loop could not be had (${answer.error})`
        : answer.mismatch ? `the run again does not match the result (${answer.mismatch}); shown as it came`
          : !loop || !loop.trajectory ? 'this iteration kept no trajectory' : '';
  detail.textContent = `attempt ${(cur.attempt || 0) + 1}, with ${cur.iteration} circumvent(s) in place: ` +
    (cur.hit ? `the path hit obstacle "${cur.hit.obstacle}" over t ∈ [${fmt(cur.hit.t_enter)}, ${fmt(cur.hit.t_exit)}] s; ` : 'the path hit no obstacle; ') +
    `${choiceWords(cur.choice)}. Outcome: ${cur.outcome || '—'}` +
    (c ? `. The circumvent added: centre ${fmt(c.center)} s, radius ${fmt(c.radius)} s, height ${fmt(c.height)}` : '') +
    (news ? `. ${news}` : '');
  if (inspecting) {
    arena.inspect = { run: state.run, trajectory: loop ? loop.trajectory : null, hit: cur.hit ? cur.hit.obstacle : null, choice: cur.choice, window };
    showPlots(loop && loop.trajectory ? { ...run, trajectory: loop.trajectory, funnel: loop.funnel } : null, run,
      window && cur.choice ? [window[0], window[1], cur.choice.side, cur.choice.dim] : null, news);
  }
  renderTable(table, log);
}

// The chosen iteration's funnel plots over the final run's, dimmed; redrawn only when what they
// show changes (not on every scrub).
function showPlots(shown, final, focus, why) {
  const key = shown ? `${state.resultVersion}|${state.run}|${state.iter}|${tMax()}` : `none|${why || ''}`;
  if (key === plotted) { if (shown) plots.setTime(state.time); return; }
  plotted = key;
  if (!shown) { plots.destroy(); plots.fEl.innerHTML = '<p class="hint"></p>'; plots.fEl.firstChild.textContent = why || ''; return; }
  const ends = shown.trajectory.t;
  plots.draw(shown, state.run, Math.max(tMax(), ends[ends.length - 1]), { ghost: final, focus });
  plots.setTime(state.time);
}
export function iterationPlotsTime(t) { if (plots && state.tab === 'iterations') plots.setTime(t); }

function renderTable(box, log) {
  const t = document.createElement('table'); t.className = 'iter-list';
  t.innerHTML = '<thead><tr><th>#</th><th>attempt</th><th>circumvents in place</th><th>hit obstacle</th><th>window [s]</th><th>choice</th><th>outcome</th></tr></thead>';
  const tb = document.createElement('tbody');
  log.forEach((e, k) => {
    const tr = document.createElement('tr');
    if (k === state.iter) tr.className = 'active';
    const cells = [k + 1, (e.attempt ?? 0) + 1, e.iteration, e.hit ? e.hit.obstacle : '—', e.hit ? `${fmt(e.hit.t_enter)} – ${fmt(e.hit.t_exit)}` : '—',
      e.choice ? `x${e.choice.dim + 1} ${e.choice.side}` : '—', e.outcome || ''];
    for (const c2 of cells) { const td = document.createElement('td'); td.textContent = String(c2); tr.appendChild(td); }
    tr.addEventListener('click', () => { state.iter = k; refresh(); });
    tb.appendChild(tr);
  });
  t.appendChild(tb);
  box.innerHTML = ''; box.appendChild(t);
}
