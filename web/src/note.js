// The arena's note: why an edit was refused (a polygon that would not be convex, ...), until the
// next edit that goes through.
import { $ } from './util.js';

export function setNote(text) {
  const n = $('arena-note');
  n.textContent = text;
  n.hidden = !text;
}
