// SPDX-License-Identifier: GPL-3.0-or-later
// Evolution view (#/evolve): the current generation's K suggestions as turning 3D thumbnails that
// play their clip on hover, with tool and parents; a click selects, "Evolve" starts the next
// generation from the selection (the first time from the repository picks) as a job with
// progress and Cancel; a lineage tree across generations and the diversity of each. The server
// keeps the run and the selection (DIR/studio/evolution), so a reload shows the same state.
import { getJSON, sendJSON, waitForJob, cancelJob } from './api.js';
import { loadEntry, Character, thumbnails } from './model.js';

const SVG = 'http://www.w3.org/2000/svg';
const el = (tag, props = {}, ...kids) => {
  const e = Object.assign(document.createElement(tag), props);
  for (const k of kids) if (k !== null && k !== undefined) e.append(k);
  return e;
};
const svg = (tag, attrs = {}, ...kids) => {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  for (const k of kids) e.append(k);
  return e;
};

const shapeName = (byId, id) => (byId.get(id) ? byId.get(id).name : `#${id}`);

function suggestionCard(s, byId, selected, onToggle) {
  const canvas = el('canvas', { title: `#${s.id}: click to select, hover to animate` });
  canvas.dataset.id = String(s.id);
  const c = el('div', { className: `card evo${selected ? ' selected' : ''}` }, canvas,
    el('div', { className: 'title' },
      el('strong', { textContent: `#${s.id} ${s.tool}` }),
      el('a', { href: `#/creature/evo/${s.id}`, textContent: 'open', title: 'Open in the creature view' })),
    el('dl', {},
      el('dt', { textContent: 'what' }), el('dd', { textContent: s.detail || '-' }),
      el('dt', { textContent: 'parents' }), el('dd', { className: 'parents', textContent: s.parents.map((p) => shapeName(byId, p)).join(' + ') }),
      el('dt', { textContent: 'parts' }), el('dd', { textContent: s.parts.join(', ') || '-' }),
      el('dt', { textContent: 'fitness' }), el('dd', { textContent: `${s.fitness.toFixed(2)} (plausibility ${s.plausibility.toFixed(2)})` })));
  c.dataset.id = String(s.id);
  canvas.addEventListener('click', () => onToggle(s.id, c));
  loadEntry(s.glb).then((gltf) => {
    const ch = new Character(gltf);
    thumbnails().add(canvas, ch);
    // The clip plays on hover only, so the gallery stays calm and the one under the pointer moves.
    canvas.addEventListener('mouseenter', () => { ch.play(0); canvas.dataset.playing = '1'; });
    canvas.addEventListener('mouseleave', () => { ch.play(-1); canvas.dataset.playing = ''; });
  }).catch((e) => { canvas.replaceWith(el('p', { className: 'error', textContent: e.message })); });
  return c;
}

// Columns per generation (0: the initial set), a node per shape, an edge from each parent to
// its child; the current selection is filled, the picks that steered a generation are ringed.
function lineageTree(evo) {
  const gens = new Map();
  for (const s of evo.shapes) {
    if (!gens.has(s.generation)) gens.set(s.generation, []);
    gens.get(s.generation).push(s);
  }
  const steered = new Set(evo.generations.flatMap((g) => g.selected_before));
  const selected = new Set(evo.selected);
  const colW = 150, rowH = 22, top = 34, left = 14;
  const rows = Math.max(1, ...[...gens.values()].map((v) => v.length));
  const width = left + colW * gens.size + 40, height = top + rowH * rows + 10;
  const pos = new Map();
  [...gens.keys()].sort((a, b) => a - b).forEach((g, col) => {
    gens.get(g).forEach((s, row) => pos.set(s.id, { x: left + col * colW + 6, y: top + row * rowH }));
  });
  const root = svg('svg', { id: 'lineage', width, height, viewBox: `0 0 ${width} ${height}`, role: 'img' });
  root.append(svg('title', {}, `lineage of run ${evo.run}`));
  const edges = svg('g', { class: 'edges' });
  root.append(edges);
  for (const s of evo.shapes)
    for (const p of s.parents) {
      const a = pos.get(p), b = pos.get(s.id);
      if (!a || !b) continue;
      // From after the parent's label (the column is 150 px, labels take about 90) to the child's node.
      const ax = a.x + 96, mx = (ax + b.x) / 2;
      const path = svg('path', { d: `M${ax},${a.y} C${mx},${a.y} ${mx},${b.y} ${b.x - 6},${b.y}`,
                                 class: selected.has(p) || steered.has(p) ? 'edge picked' : 'edge' });
      path.dataset.from = String(p);
      path.dataset.to = String(s.id);
      edges.append(path);
    }
  [...gens.keys()].sort((a, b) => a - b).forEach((g, col) => {
    const stats = evo.generations.find((x) => x.generation === g);
    const head = g === 0 ? 'initial set' : `gen ${g}` + (stats ? ` · div ${stats.diversity.toFixed(3)}` : '');
    const group = svg('g', { class: 'generation' });
    group.dataset.generation = String(g);
    group.append(svg('text', { x: left + col * colW, y: 16, class: 'head' }, head));
    for (const s of gens.get(g)) {
      const { x, y } = pos.get(s.id);
      const cls = ['node', selected.has(s.id) ? 'selected' : '', steered.has(s.id) ? 'steered' : ''].join(' ').trim();
      const node = svg('g', { class: cls, transform: `translate(${x},${y})` },
        svg('circle', { r: 5 }),
        svg('text', { x: 9, y: 4 }, g === 0 ? s.name : `${s.id} ${s.tool}`));
      node.dataset.id = String(s.id);
      node.append(svg('title', {}, `#${s.id} ${s.name}: ${s.tool} ${s.detail || ''} (parents ${s.parents.join(', ') || 'none'})`));
      group.append(node);
    }
    root.append(group);
  });
  return root;
}

// Diversity (mean pairwise descriptor distance of the suggestions) of every generation, as bars.
function diversityFigure(evo) {
  const gs = evo.generations;
  const w = 40 + 56 * Math.max(gs.length, 1), h = 130, base = 100;
  const max = Math.max(1e-9, ...gs.map((g) => g.diversity));
  const root = svg('svg', { id: 'diversity', width: w, height: h, viewBox: `0 0 ${w} ${h}`, role: 'img' });
  root.append(svg('title', {}, 'diversity per generation'));
  root.append(svg('line', { x1: 30, y1: base, x2: w - 6, y2: base, class: 'axis' }));
  gs.forEach((g, i) => {
    const bh = 80 * g.diversity / max, x = 40 + 56 * i;
    const bar = svg('rect', { x, y: base - bh, width: 36, height: bh, class: 'bar' });
    bar.dataset.generation = String(g.generation);
    bar.dataset.diversity = String(g.diversity);
    root.append(bar,
      svg('text', { x: x + 18, y: base - bh - 4, class: 'value' }, g.diversity.toFixed(3)),
      svg('text', { x: x + 18, y: base + 16, class: 'label' }, `gen ${g.generation}`));
  });
  return root;
}

// An evolution shape as the creature view's entry (#/creature/evo/ID): counts from the glb.
export async function suggestionEntry(id) {
  const evo = await getJSON('/api/evolution');
  const s = evo.shapes.find((x) => String(x.id) === String(id));
  if (!s) throw new Error(`no shape ${id} in the current evolution run`);
  const gltf = await loadEntry(s.glb);
  let vertices = 0, triangles = 0;
  const bones = new Set();
  gltf.scene.traverse((o) => {
    if (!o.isMesh) return;
    vertices += o.geometry.attributes.position.count;
    triangles += (o.geometry.index ? o.geometry.index.count : o.geometry.attributes.position.count) / 3;
    if (o.skeleton) o.skeleton.bones.forEach((b) => bones.add(b));
  });
  const meta = (gltf.scene.userData && gltf.scene.userData.chimera) || {};
  const parts = (Array.isArray(meta.parts) ? meta.parts : []).map((p) => ({ label: p.label, joints: p.joints || [] }));
  return {
    name: `${s.name} (generation ${s.generation})`, glb: s.glb, class: s.tool,
    source: `${s.detail || s.tool}; parents ${s.parents.join(', ') || 'none'}; run ${evo.run}`,
    labels: [...new Set(parts.map((p) => p.label))], parts, symmetry: null,
    vertices, triangles, joints: bones.size, ingest_seconds: 0,
  };
}

export async function evolveView(root) {
  const [evo, session, jobs] = await Promise.all([getJSON('/api/evolution'), getJSON('/api/session'), getJSON('/api/jobs')]);
  const byId = new Map(evo.shapes.map((s) => [s.id, s]));
  let selected = new Set(evo.selected);

  const go = el('button', { id: 'evolve-go', textContent: evo.run ? 'Evolve' : 'Evolve from the repository picks' });
  const restart = el('button', { id: 'evolve-restart', textContent: 'Start over from the picks', hidden: !evo.run });
  const count = el('input', { type: 'number', id: 'evolve-count', min: 1, max: 48, value: evo.count || 12, title: 'suggestions per generation (a new run)' });
  const bar = el('progress', { max: 1, value: 0, hidden: true, id: 'evolve-progress' });
  const cancel = el('button', { textContent: 'Cancel', hidden: true, id: 'evolve-cancel' });
  const msg = el('span', { id: 'evolve-message', className: 'muted' });
  const selInfo = el('span', { id: 'evolve-selected', className: 'muted' });
  const grid = el('div', { className: 'grid', id: 'evolve-grid' });
  const showSel = () => {
    selInfo.textContent = evo.run ? `${selected.size} selected${selected.size ? `: ${[...selected].map((i) => `#${i}`).join(', ')}` : ''}` : '';
  };

  const picks = session.selected || [];
  const head = evo.run
    ? `Generation ${evo.generation} of run ${evo.run}: ${evo.suggestions.length} suggestions` +
      (evo.stopped ? ' (diversity fell below the threshold: select shapes to go on)' : '')
    : picks.length ? `No evolution yet. The initial set is the repository picks: ${picks.join(', ')}.`
      : 'No evolution yet: pick the initial set in the repository view.';

  const tree = el('div', { className: 'lineage' });
  const redrawTree = () => tree.replaceChildren(lineageTree({ ...evo, selected: [...selected] }));
  const onToggle = async (id, card) => {
    if (selected.has(id)) selected.delete(id); else selected.add(id);
    card.classList.toggle('selected', selected.has(id));
    showSel();
    redrawTree();
    try {
      const r = await sendJSON('PUT', '/api/evolution/selection', { run: evo.run, selected: [...selected] });
      selected = new Set(r.selected);
    } catch (e) { msg.className = 'error'; msg.textContent = e.message; }
  };
  grid.replaceChildren(...evo.suggestions.map((s) => suggestionCard(s, byId, selected.has(s.id), onToggle)));

  let job = null;
  cancel.addEventListener('click', () => { if (job) cancelJob(job).catch((e) => { msg.textContent = e.message; }); });
  const follow = async (id) => {
    job = id;
    go.disabled = restart.disabled = true; bar.hidden = cancel.hidden = false; msg.className = 'muted';
    try {
      const done = await waitForJob(id, (j) => { bar.value = j.progress; msg.textContent = `${j.state}: ${j.step || 'waiting'}`; });
      if (done.state === 'done') {
        if (location.hash.startsWith('#/evolve')) await evolveView(root);
        return;
      }
      msg.className = done.state === 'cancelled' ? 'muted' : 'error';
      msg.textContent = done.state === 'failed' ? done.error.message : `${done.state}: nothing was written`;
    } catch (e) {
      msg.className = 'error'; msg.textContent = e.message;
    } finally {
      go.disabled = restart.disabled = false; bar.hidden = cancel.hidden = true; job = null;
    }
  };
  const start = async (body) => {
    msg.className = 'muted'; msg.textContent = 'starting';
    try {
      const r = await sendJSON('POST', '/api/evolve', body);
      await follow(r.job);
    } catch (e) { msg.className = 'error'; msg.textContent = e.message; }
  };
  const fromPicks = () => {
    if (!picks.length) { msg.className = 'error'; msg.textContent = 'pick characters in the repository view first'; return; }
    start({ from: picks, count: Number(count.value) || 12 });
  };
  go.addEventListener('click', () => (evo.run ? start({ select: [...selected], run: evo.run }) : fromPicks()));
  restart.addEventListener('click', fromPicks);

  root.replaceChildren(
    el('h2', { textContent: 'Evolution' }),
    el('div', { className: 'toolbar' }, go, restart, el('label', {}, 'K ', count), bar, cancel, msg),
    el('p', { id: 'evolve-head' }, head, ' ', selInfo),
    grid,
    evo.run ? el('div', { className: 'evo-figures' },
      el('div', {}, el('h3', { textContent: 'Lineage' }), tree),
      el('div', {}, el('h3', { textContent: 'Diversity per generation' }), diversityFigure(evo))) : null);
  showSel();
  if (evo.run) redrawTree();
  root.dataset.generation = String(evo.generation);
  // A job still running (started before a reload, or in another tab): follow it here too.
  const running = jobs.jobs.find((j) => j.kind === 'evolve' && (j.state === 'queued' || j.state === 'running'));
  if (running) follow(running.id);
}
