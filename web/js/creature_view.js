// SPDX-License-Identifier: GPL-3.0-or-later
// Creature view: one entry full size: play each clip, show the skeleton, colour the labelled parts.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { getJSON } from './api.js';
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
  const ch = new Character(await loadEntry(entry.glb));
  scene.add(ch.root);
  const grid = new THREE.GridHelper(ch.box.getSize(new THREE.Vector3()).length() * 1.5, 12, 0xaaaaaa, 0xcccccc);
  scene.add(grid);
  const camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);
  const centre = ch.frame(camera, 0.5, 0.8);
  const controls = new OrbitControls(camera, canvas);
  controls.target.copy(centre);
  controls.update();

  // Clips, skeleton and parts.
  const clipButtons = ch.clips.map((c, i) => {
    const b = el('button', { textContent: c.name || `clip ${i}` });
    b.dataset.clip = String(i);
    b.addEventListener('click', () => {
      const on = !b.classList.contains('playing');
      clipButtons.forEach((x) => x.classList.remove('playing'));
      if (on) b.classList.add('playing');
      ch.play(on ? i : -1);
      canvas.dataset.clip = on ? String(i) : '';
    });
    return b;
  });
  const skel = el('input', { type: 'checkbox', id: 'toggle-skeleton' });
  skel.addEventListener('change', () => { ch.skeleton.visible = skel.checked; });
  const parts = el('input', { type: 'checkbox', id: 'toggle-parts' });
  const legend = el('div', { className: 'legend', hidden: true });
  for (const label of ch.partLabels())
    legend.append(el('span', {}, el('i', { style: `background:#${partColor(label).getHexString()}` }), label));
  parts.addEventListener('change', () => { ch.showParts(parts.checked); legend.hidden = !parts.checked; });
  const sym = entry.symmetry ? `normal (${entry.symmetry.normal.map((v) => v.toFixed(2)).join(', ')}), error ${Number(entry.symmetry.error).toPrecision(2)}` : 'none found';
  info.append(
    el('h3', { textContent: 'Clips' }),
    clipButtons.length ? el('div', {}, ...clipButtons) : el('p', { className: 'muted', textContent: 'no clips' }),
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
