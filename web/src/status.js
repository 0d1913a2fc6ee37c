// The status line of the scrubber bar.
import { $, setTextWithLinks } from './util.js';

export function setStatus(text, error = false) { const s = $('status'); setTextWithLinks(s, text); s.title = text; s.classList.toggle('error', error); }
