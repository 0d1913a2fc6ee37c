// The help page: the README (GET /api/v1/readme) rendered with marked, each heading given an id
// (its text as a slug); ?section=… scrolls to the first heading whose text begins with it, and
// &erratum=N to the Nth item of the list under it, both marked. The studio's messages link here.
import { marked } from '/node_modules/marked/lib/marked.esm.js';

const main = document.getElementById('help');

function slug(text) {
  return text.toLowerCase().trim().replace(/[^\p{L}\p{N}\s-]/gu, '').replace(/\s+/g, '-');
}

// The element the address asks for: a heading by section (and one of its list's items), or
// by its id (#slug); null when there is none.
function wanted(params, hash) {
  const section = params.get('section');
  if (!section) return hash ? document.getElementById(decodeURIComponent(hash.slice(1))) : null;
  const heading = [...main.querySelectorAll('h1, h2, h3, h4')]
    .find((h) => h.textContent.trim().startsWith(section));
  if (!heading) return null;
  const n = Number(params.get('erratum'));
  if (!Number.isInteger(n) || n < 1) return heading;
  for (let e = heading.nextElementSibling; e && !/^H[1-4]$/.test(e.tagName); e = e.nextElementSibling) {
    if (e.tagName === 'OL') return e.children[n - 1] || heading;
  }
  return heading;
}

async function show() {
  let text;
  try {
    const res = await fetch('/api/v1/readme');
    if (!res.ok) {
      const body = await res.json().catch(() => ({}));
      throw new Error(body.detail || `HTTP ${res.status}`);
    }
    text = await res.text();
  } catch (err) {
    main.innerHTML = '';
    const p = document.createElement('p');
    p.className = 'help-error';
    p.textContent = `The README could not be loaded: ${err.message}`;
    main.append(p);
    return;
  }
  main.innerHTML = marked.parse(text);
  for (const h of main.querySelectorAll('h1, h2, h3, h4')) h.id = slug(h.textContent);
  const params = new URLSearchParams(location.search);
  const target = wanted(params, location.hash);
  if (target) {
    target.classList.add('target');
    target.scrollIntoView({ block: 'center' });
  } else if (params.get('section')) {
    const p = document.createElement('p');
    p.className = 'help-error';
    p.textContent = `The README has no section "${params.get('section')}".`;
    main.prepend(p);
  }
  document.title = `FunnelRAS help${params.get('section') ? ': ' + params.get('section') : ''}`;
  document.body.dataset.ready = 'true';
}

show();
