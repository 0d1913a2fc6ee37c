// The iterations inspector: the chosen run's log of Algorithm 1, entry by entry.
import { state } from '../state.js';
import { $, fmt } from '../util.js';
import { arena } from '../views.js';

export function renderIterations() {
  const box = $('iterations');
  const run = state.result && state.result.runs[state.run];
  arena.iterHit = null;
  if (!run) { box.innerHTML = '<p class="hint">no result yet</p>'; return; }
  const log = run.log || [];
  box.innerHTML = '';
  const nav = document.createElement('div'); nav.className = 'iter-nav';
  const prev = document.createElement('button'); prev.type = 'button'; prev.textContent = '◀ previous'; prev.id = 'iter-prev';
  const next = document.createElement('button'); next.type = 'button'; next.textContent = 'next ▶'; next.id = 'iter-next';
  const lab = document.createElement('span');
  state.iter = Math.min(state.iter, Math.max(0, log.length - 1));
  lab.textContent = log.length ? `entry ${state.iter + 1} of ${log.length} · run T${state.run + 1}: ${run.status}, ${run.iterations} iterations, ${run.attempts} attempt(s), end: ${run.end}`
    : `run T${state.run + 1}: ${run.status}; the log is empty (no obstacle was hit)`;
  prev.disabled = state.iter <= 0; next.disabled = state.iter >= log.length - 1;
  prev.addEventListener('click', () => { state.iter--; renderIterations(); arena.render(); });
  next.addEventListener('click', () => { state.iter++; renderIterations(); arena.render(); });
  nav.append(prev, next, lab); box.appendChild(nav);
  if (!log.length) return;
  // circumvents of the final attempt, in the order the log added them
  const lastAttempt = Math.max(...log.map((e) => e.attempt || 0));
  let ci = 0;
  const added = log.map((e) => ((e.attempt || 0) === lastAttempt && /^added/.test(e.outcome || '') ? (run.circumvents || [])[ci++] : null));
  const cur = log[state.iter];
  const det = document.createElement('p');
  const c = added[state.iter];
  det.textContent = `hit: ${cur.hit ? `obstacle "${cur.hit.obstacle}" over t ∈ [${fmt(cur.hit.t_enter)}, ${fmt(cur.hit.t_exit)}] s` : 'none'}` +
    ` · choice: ${cur.choice ? `component ${cur.choice.dim}, ${cur.choice.side} side — ${cur.choice.why}` : '—'}` +
    ` · outcome: ${cur.outcome || '—'}` +
    (c ? ` · circumvent: centre ${fmt(c.center)} s, radius ${fmt(c.radius)} s, height ${fmt(c.height)}` : '');
  box.appendChild(det);
  if (cur.hit && state.tab === 'iterations') arena.iterHit = cur.hit.obstacle;
  const t = document.createElement('table'); t.className = 'iter-list';
  t.innerHTML = '<thead><tr><th>attempt</th><th>iter.</th><th>hit obstacle</th><th>window [s]</th><th>choice</th><th>outcome</th></tr></thead>';
  const tb = document.createElement('tbody');
  log.forEach((e, k) => {
    const tr = document.createElement('tr');
    if (k === state.iter) tr.className = 'active';
    const cells = [e.attempt ?? 0, e.iteration, e.hit ? e.hit.obstacle : '—', e.hit ? `${fmt(e.hit.t_enter)} – ${fmt(e.hit.t_exit)}` : '—',
      e.choice ? `x${e.choice.dim + 1} ${e.choice.side}` : '—', e.outcome || ''];
    for (const c2 of cells) { const td = document.createElement('td'); td.textContent = String(c2); tr.appendChild(td); }
    tr.addEventListener('click', () => { state.iter = k; renderIterations(); arena.render(); });
    tb.appendChild(tr);
  });
  t.appendChild(tb); box.appendChild(t);
}
