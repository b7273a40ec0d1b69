// SPDX-License-Identifier: GPL-3.0-or-later
// Creature view: one entry full size: play each clip, show the skeleton, colour the labelled parts,
// and give it a new motion (a gait, a wing flap, a survey or a retargeted BVH) as an animate job.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { getJSON, sendJSON, waitForJob, cancelJob } from './api.js';
import { loadEntry, Character, lights, partColor } from './model.js';
import { suggestionEntry } from './evolve_view.js';

const el = (tag, props = {}, ...kids) => {
  const e = Object.assign(document.createElement(tag), props);
  for (const k of kids) if (k !== null && k !== undefined) e.append(k);
  return e;
};

let active = null;  // the running view, stopped when the route changes

export function stopCreature() {
  if (active) { active.stop(); active = null; }
}

export async function creatureView(root, name) {
  stopCreature();
  if (!name) {
    const repo = await getJSON('/api/repo');
    root.replaceChildren(el('h2', { textContent: 'Creature' }),
      el('p', { textContent: 'Open a character:' }),
      el('ul', {}, ...repo.entries.map((e) => el('li', {}, el('a', { href: `#/creature/${encodeURIComponent(e.name)}`, textContent: e.name })))));
    return;
  }
  // evo/ID: a suggestion of the current evolution run, not a repository entry.
  const entry = name.startsWith('evo/') ? await suggestionEntry(name.slice(4)) : await getJSON(`/api/repo/${encodeURIComponent(name)}`);
  const canvas = el('canvas', { id: 'creature-canvas' });
  const info = el('div', { className: 'info' });
  root.replaceChildren(el('h2', { textContent: entry.name }), el('div', { className: 'creature' }, canvas, info));

  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xe9ecef);
  lights(scene);
  let ch = new Character(await loadEntry(entry.glb));
  scene.add(ch.root);
  const grid = new THREE.GridHelper(ch.box.getSize(new THREE.Vector3()).length() * 1.5, 12, 0xaaaaaa, 0xcccccc);
  scene.add(grid);
  const camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);
  const centre = ch.frame(camera, 0.5, 0.8);
  const controls = new OrbitControls(camera, canvas);
  controls.target.copy(centre);
  controls.update();

  // Clips, skeleton and parts; rebuilt when a motion job replaces the character.
  const clipBox = el('div', { id: 'clip-buttons' });
  let clipButtons = [];
  const play = (i) => {
    clipButtons.forEach((x, k) => x.classList.toggle('playing', k === i));
    ch.play(i);
    canvas.dataset.clip = i >= 0 ? String(i) : '';
  };
  const skel = el('input', { type: 'checkbox', id: 'toggle-skeleton' });
  skel.addEventListener('change', () => { ch.skeleton.visible = skel.checked; });
  const parts = el('input', { type: 'checkbox', id: 'toggle-parts' });
  const legend = el('div', { className: 'legend', hidden: true });
  parts.addEventListener('change', () => { ch.showParts(parts.checked); legend.hidden = !parts.checked; });
  const fill = () => {
    clipButtons = ch.clips.map((c, i) => {
      const b = el('button', { textContent: c.name || `clip ${i}` });
      b.dataset.clip = String(i);
      b.addEventListener('click', () => play(b.classList.contains('playing') ? -1 : i));
      return b;
    });
    clipBox.replaceChildren(...(clipButtons.length ? clipButtons : [el('p', { className: 'muted', textContent: 'no clips' })]));
    legend.replaceChildren(...ch.partLabels().map((label) =>
      el('span', {}, el('i', { style: `background:#${partColor(label).getHexString()}` }), label)));
    ch.skeleton.visible = skel.checked;
    ch.showParts(parts.checked);
  };
  fill();
  const motion = motionControls(name, async (result) => {
    // The animated glb replaces the character in place (same camera), and its new clip plays.
    const next = new Character(await loadEntry(result.glb));
    scene.remove(ch.root);
    ch = next;
    scene.add(ch.root);
    fill();
    play(0);
    canvas.dataset.motion = result.clip;
  });
  const sym = entry.symmetry ? `normal (${entry.symmetry.normal.map((v) => v.toFixed(2)).join(', ')}), error ${Number(entry.symmetry.error).toPrecision(2)}` : 'none found';
  info.append(
    el('h3', { textContent: 'Clips' }),
    clipBox,
    el('h3', { textContent: 'Motion' }), motion,
    el('h3', { textContent: 'Show' }),
    el('label', {}, skel, ' skeleton'), el('br'),
    el('label', {}, parts, ' labelled parts'), legend,
    el('h3', { textContent: 'Entry' }),
    el('dl', {},
      el('dt', { textContent: 'class' }), el('dd', { textContent: entry.class }),
      el('dt', { textContent: 'source' }), el('dd', { textContent: entry.source }),
      el('dt', { textContent: 'labels' }), el('dd', { textContent: entry.labels.join(', ') }),
      el('dt', { textContent: 'parts' }), el('dd', { textContent: entry.parts.map((p) => `${p.label} (${p.joints.length} joints)`).join(', ') }),
      el('dt', { textContent: 'symmetry' }), el('dd', { textContent: sym }),
      el('dt', { textContent: 'mesh' }), el('dd', { textContent: `${entry.vertices} vertices, ${entry.triangles} triangles` }),
      el('dt', { textContent: 'joints' }), el('dd', { textContent: String(entry.joints) }),
      el('dt', { textContent: 'ingest' }), el('dd', { textContent: `${entry.ingest_seconds.toFixed(2)} s` })),
    el('p', {}, el('a', { href: entry.glb, download: `${entry.name}.glb`, textContent: 'Download the glb' })),
    el('p', {}, el('a', { id: 'to-fabricate', href: `#/fabricate/${encodeURIComponent(entry.name)}`, textContent: 'Fabricate…' })));

  const clock = new THREE.Clock();
  let running = true;
  let frames = 0;
  const resize = () => {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== Math.floor(w * renderer.getPixelRatio()) || canvas.height !== Math.floor(h * renderer.getPixelRatio())) {
      renderer.setSize(w, h, false);
      camera.aspect = w / Math.max(h, 1);
      camera.updateProjectionMatrix();
    }
  };
  const loop = () => {
    if (!running) return;
    resize();
    ch.update(Math.min(clock.getDelta(), 0.1));
    controls.update();
    renderer.render(scene, camera);
    if (++frames === 2) canvas.dataset.rendered = '1';
    requestAnimationFrame(loop);
  };
  active = { stop: () => { running = false; controls.dispose(); renderer.dispose(); } };
  requestAnimationFrame(loop);
}

// The "Motion" controls: a button per procedural motion and a BVH selector (bundled and uploaded
// motions, GET /api/bvh); each starts an animate job (POST /api/animate) with a progress bar and
// Cancel. onDone(result) gets the job's result once the new glb is written.
function motionControls(name, onDone) {
  const source = name.startsWith('evo/') ? { evo: Number(name.slice(4)) } : { name };
  const buttons = [['walk', 'Walk'], ['trot', 'Trot'], ['flap', 'Flap wings'], ['survey', 'Survey']].map(([mode, text]) => {
    const b = el('button', { textContent: text });
    b.dataset.motion = mode;
    b.addEventListener('click', () => start({ mode }));
    return b;
  });
  const select = el('select', { id: 'motion-bvh' });
  const retarget = el('button', { id: 'motion-retarget', textContent: 'Retarget BVH' });
  retarget.addEventListener('click', () => { if (select.value) start({ mode: 'bvh', bvh: select.value }); });
  const file = el('input', { type: 'file', accept: '.bvh', id: 'motion-upload' });
  const bar = el('progress', { id: 'motion-progress', max: 1, value: 0, hidden: true });
  const cancel = el('button', { id: 'motion-cancel', textContent: 'Cancel', hidden: true });
  const msg = el('p', { id: 'motion-msg', className: 'muted' });
  const download = el('a', { id: 'motion-download', hidden: true });
  const box = el('div', { id: 'motion' }, el('div', {}, ...buttons), el('div', {}, select, retarget),
    el('label', { className: 'muted' }, 'add a .bvh: ', file), el('div', {}, bar, cancel), msg, download);
  let jobId = null;

  const refill = async (chosen) => {
    const list = await getJSON('/api/bvh');
    select.replaceChildren(...list.motions.filter((m) => !m.load_error).map((m) =>
      el('option', { value: m.name, textContent: `${m.name} (${m.duration_s.toFixed(1)} s)` })));
    if (chosen) select.value = chosen;
    retarget.disabled = !list.motions.length;
  };
  refill().catch((e) => { msg.textContent = e.message; });
  file.addEventListener('change', async () => {
    if (!file.files.length) return;
    const form = new FormData();
    form.append('file', file.files[0], file.files[0].name);
    try {
      const res = await fetch('/api/bvh', { method: 'POST', body: form });
      const body = await res.json();
      if (!res.ok) throw new Error(body.error || `HTTP ${res.status}`);
      await refill(body.name);
      msg.textContent = `${body.name}: ${body.status}`;
    } catch (e) { msg.textContent = e.message; msg.className = 'error'; }
    file.value = '';
  });
  cancel.addEventListener('click', () => { if (jobId) cancelJob(jobId).catch((e) => { msg.textContent = e.message; }); });

  const busy = (on) => {
    for (const b of [...buttons, retarget]) b.disabled = on;
    bar.hidden = cancel.hidden = !on;
    box.dataset.state = on ? 'running' : '';
  };
  async function start(request) {
    msg.className = 'muted';
    msg.textContent = `${request.mode}: starting…`;
    busy(true);
    bar.value = 0;
    try {
      const { job } = await sendJSON('POST', '/api/animate', { ...source, ...request });
      jobId = job;
      const end = await waitForJob(job, (s) => { bar.value = s.progress || 0; msg.textContent = `${s.state}: ${s.step || ''}`; }, 150);
      if (end.state !== 'done') throw new Error(end.state === 'failed' ? end.error.message : `the job was ${end.state}`);
      const r = end.result;
      await onDone(r);
      msg.textContent = `clip '${r.clip}' (${r.mode}, ${r.duration_s.toFixed(2)} s, ${r.channels} joints animated) is first now`;
      download.href = r.glb;
      download.download = `${r.name}-${r.clip}.glb`;
      download.textContent = `Download the glb with '${r.clip}'`;
      download.hidden = false;
      box.dataset.state = 'done';
    } catch (e) {
      msg.textContent = e.message;
      msg.className = 'error';
      box.dataset.state = 'failed';
    } finally {
      jobId = null;
      bar.hidden = cancel.hidden = true;
      for (const b of [...buttons, retarget]) b.disabled = false;
      if (box.dataset.state === 'running') box.dataset.state = '';
    }
  }
  return box;
}
