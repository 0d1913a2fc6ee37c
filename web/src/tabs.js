// The views' tabs: Funnels, Input, 3D tube, Iterations; arrow keys move between them.
import { state } from './state.js';
import { $ } from './util.js';
import { arena, plots, showTube } from './views.js';
import { renderIterations } from './panels/iterations.js';
import { tabPicture } from './io.js';
import { keepAddress } from './persistence.js';

export const TABS = ['funnels', 'input', 'tube', 'iterations'];

export async function showTab(name) {
  state.tab = name;
  for (const t of TABS) {
    const on = t === name;
    $('tab-' + t).setAttribute('aria-selected', String(on));
    $('tab-' + t).tabIndex = on ? 0 : -1;
    $('view-' + t).hidden = !on;
  }
  // the export picker's tab PNG names what it saves; the iterations log has none
  const png = $('export-picker').querySelector('option[value="plots-png"]');
  const what = tabPicture(name);
  png.textContent = what ? `${what} PNG` : 'tab PNG (none for the Iterations log)';
  png.disabled = !what;
  if (name === 'tube') await showTube();
  if (name === 'funnels' || name === 'input') { plots.resize(); plots.setTime(state.time); }
  renderIterations();
  arena.render();
  keepAddress();
}

export function wireTabs() {
  for (const t of TABS) {
    $('tab-' + t).addEventListener('click', () => showTab(t));
    $('tab-' + t).addEventListener('keydown', (e) => {
      if (e.key !== 'ArrowLeft' && e.key !== 'ArrowRight') return;
      e.preventDefault(); e.stopPropagation();
      const k = (TABS.indexOf(t) + (e.key === 'ArrowRight' ? 1 : TABS.length - 1)) % TABS.length;
      showTab(TABS[k]); $('tab-' + TABS[k]).focus();
    });
  }
}
