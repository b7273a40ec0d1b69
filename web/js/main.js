// SPDX-License-Identifier: GPL-3.0-or-later
// Hash routes: #/repo (default), #/evolve, #/creature, #/creature/NAME, #/creature/evo/ID (a suggestion). Phase 2 adds #/evolve and #/fabricate.
import { getJSON } from './api.js';
import { repoView } from './repo_view.js';
import { creatureView, stopCreature } from './creature_view.js';
import { fabricateView, stopFabricate } from './fabricate_view.js';
import { evolveView } from './evolve_view.js';

const view = document.getElementById('view');
const status = document.getElementById('status');

async function route() {
  const [, page = 'repo', ...rest] = location.hash.replace(/^#/, '').split('/');
  for (const a of document.querySelectorAll('header nav a')) a.classList.toggle('active', a.dataset.view === page);
  try {
    if (page !== 'fabricate') stopFabricate();
    if (page === 'evolve') { stopCreature(); await evolveView(view); }
    else if (page === 'creature') await creatureView(view, rest.length ? decodeURIComponent(rest.join('/')) : '');
    else if (page === 'fabricate') { stopCreature(); await fabricateView(view, rest.length ? decodeURIComponent(rest.join('/')) : ''); }
    else { stopCreature(); await repoView(view); }
  } catch (e) {
    view.replaceChildren(Object.assign(document.createElement('p'), { className: 'error', textContent: e.message }));
  }
  view.dataset.ready = page;
}

window.addEventListener('hashchange', route);
getJSON('/api/status').then((s) => { status.textContent = `repository ${s.repo}`; }).catch(() => {});
route();
