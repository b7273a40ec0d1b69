// SPDX-License-Identifier: GPL-3.0-or-later
// Repository view: every entry as an animated 3D thumbnail with its class, labels, parts and
// symmetry; checkboxes pick the initial set (kept in the server's session file); an upload form
// adds a character through the same ingest as `chimera ingest`.
import { getJSON, sendJSON, upload, waitForJob, cancelJob } from './api.js';
import { loadEntry, Character, thumbnails } from './model.js';

const el = (tag, props = {}, ...kids) => {
  const e = Object.assign(document.createElement(tag), props);
  for (const k of kids) if (k !== null && k !== undefined) e.append(k);
  return e;
};

function symmetryText(s) {
  if (!s) return 'none found';
  const n = s.normal.map((v) => v.toFixed(2)).join(', ');
  return `plane (${n}), error ${Number(s.error).toPrecision(2)}`;
}

function card(entry, picked, onPick) {
  const canvas = el('canvas', { title: `Open ${entry.name}` });
  canvas.dataset.name = entry.name;
  canvas.addEventListener('click', () => { location.hash = `#/creature/${encodeURIComponent(entry.name)}`; });
  const box = el('input', { type: 'checkbox', checked: picked, title: 'Pick for the initial set' });
  box.dataset.pick = entry.name;
  const c = el('div', { className: `card${picked ? ' picked' : ''}` }, canvas,
    el('div', { className: 'title' },
      el('a', { href: `#/creature/${encodeURIComponent(entry.name)}`, textContent: entry.name }),
      el('label', {}, box, ' pick')),
    el('dl', {},
      el('dt', { textContent: 'class' }), el('dd', { textContent: entry.class }),
      el('dt', { textContent: 'labels' }), el('dd', { textContent: entry.labels.join(', ') || '-' }),
      el('dt', { textContent: 'parts' }), el('dd', { textContent: entry.parts.map((p) => p.label).join(', ') || '-' }),
      el('dt', { textContent: 'symmetry' }), el('dd', { textContent: symmetryText(entry.symmetry) }),
      el('dt', { textContent: 'clips' }), el('dd', { textContent: entry.clip_list.map((c) => c.name).join(', ') || 'none' }),
      el('dt', { textContent: 'size' }), el('dd', { textContent: `${entry.vertices} vertices, ${entry.joints} joints` })));
  c.dataset.entry = entry.name;
  box.addEventListener('change', () => { c.classList.toggle('picked', box.checked); onPick(entry.name, box.checked); });
  loadEntry(entry.glb).then((gltf) => {
    const ch = new Character(gltf);
    ch.play(0);
    thumbnails().add(canvas, ch);
  }).catch((e) => { canvas.replaceWith(el('p', { className: 'error', textContent: e.message })); });
  return c;
}

function uploadForm(onAdded) {
  const file = el('input', { type: 'file', accept: '.glb,.gltf,.iqm,.off,.obj,.fbx,.dae,.ply,.stl,.x', id: 'upload-file' });
  const cls = el('select', { id: 'upload-class' }, ...['auto', 'humanoid', 'quadruped', 'bird'].map((c) => el('option', { value: c, textContent: c })));
  const go = el('button', { textContent: 'Upload and ingest', id: 'upload-go' });
  const bar = el('progress', { max: 1, value: 0, hidden: true, id: 'upload-progress' });
  const cancel = el('button', { textContent: 'Cancel', hidden: true });
  const msg = el('span', { id: 'upload-message' });
  let job = null;
  cancel.addEventListener('click', () => { if (job) cancelJob(job).catch((e) => { msg.textContent = e.message; }); });
  go.addEventListener('click', async () => {
    if (!file.files.length) { msg.textContent = 'choose a file first'; return; }
    go.disabled = true; bar.hidden = false; bar.value = 0; msg.className = ''; msg.textContent = 'uploading';
    try {
      const r = await upload(file.files[0], { characterClass: cls.value, onProgress: (f) => { bar.value = 0.2 * f; } });
      if (r.status === 'unchanged') { msg.textContent = `already in the repository as ${r.name}`; return; }
      job = r.job; cancel.hidden = false;
      const done = await waitForJob(job, (j) => { bar.value = 0.2 + 0.8 * j.progress; msg.textContent = `${j.state}: ${j.step}`; });
      if (done.state === 'done') {
        msg.textContent = done.result.status === 'added' ? `added ${done.result.name}` : `already in the repository as ${done.result.name}`;
        onAdded();
      } else {
        msg.className = 'error';
        msg.textContent = done.state === 'failed' ? done.error.file ? `${done.error.file}: ${done.error.message}` : done.error.message : done.state;
      }
    } catch (e) {
      msg.className = 'error'; msg.textContent = e.message;
    } finally {
      go.disabled = false; cancel.hidden = true; job = null;
    }
  });
  return el('div', { className: 'upload' }, el('strong', { textContent: 'Add a character' }), file, 'class', cls, go, bar, cancel, msg);
}

export async function repoView(root) {
  const grid = el('div', { className: 'grid', id: 'repo-grid' });
  const count = el('span', { className: 'muted', id: 'picked-count' });
  root.replaceChildren(el('h2', { textContent: 'Repository' }),
    el('div', { className: 'toolbar' }, uploadForm(() => render()), count), grid);
  let picked = new Set();
  const showCount = () => { count.textContent = `${picked.size} picked for the initial set`; };
  const onPick = async (name, on) => {
    if (on) picked.add(name); else picked.delete(name);
    showCount();
    try { await sendJSON('PUT', '/api/session', { selected: [...picked] }); } catch (e) { count.textContent = e.message; }
  };
  async function render() {
    const [repo, session] = await Promise.all([getJSON('/api/repo'), getJSON('/api/session')]);
    const names = new Set(repo.entries.map((e) => e.name));
    picked = new Set(session.selected.filter((n) => names.has(n)));
    showCount();
    grid.replaceChildren(...repo.entries.map((e) => card(e, picked.has(e.name), onPick)));
    if (!repo.entries.length) grid.append(el('p', { className: 'muted', textContent: 'The repository is empty: upload a character.' }));
  }
  await render();
}
