// The status line of the scrubber bar.
import { $ } from './util.js';

export function setStatus(text, error = false) { const s = $('status'); s.textContent = text; s.title = text; s.classList.toggle('error', error); }
