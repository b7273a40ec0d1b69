// SPDX-License-Identifier: GPL-3.0-or-later
// Fabrication view (#/fabricate/NAME): the skeleton over the see-through mesh, pins dragged on a
// sphere around each joint (paper figure 9), the joint type they imply, a "Fabricate" job with
// progress and cancel, then the pieces, the carved interior, each pose's centre of mass and
// support polygon, and the downloads.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { STLLoader } from 'three/addons/loaders/STLLoader.js';
import { getJSON, sendJSON, waitForJob, cancelJob } from './api.js';
import { loadEntry, lights } from './model.js';

const el = (tag, props = {}, ...kids) => {
  const e = Object.assign(document.createElement(tag), props);
  for (const k of kids) if (k !== null && k !== undefined) e.append(k);
  return e;
};

// The rule of src/chimera/fabricate/joint_from_pins.cpp, for display while dragging (the server
// decides): bone and pins in one plane through the centre (within tolTheDeg) make a hinge about
// its normal with the pins' angular range, otherwise a ball whose cone holds every pin.
export function typeFromPins(bone, pins, tolDeg = 10) {
  if (!pins.length) return null;
  const b = bone.clone().normalize();
  const d = pins.map((p) => p.clone().normalize());
  // Plane through b best fitting the pins: smallest eigenvector of the 2x2 scatter across b.
  const u = Math.abs(b.x) < 0.9 ? new THREE.Vector3(1, 0, 0) : new THREE.Vector3(0, 1, 0);
  u.sub(b.clone().multiplyScalar(u.dot(b))).normalize();
  const v = b.clone().cross(u);
  let sxx = 0, sxy = 0, syy = 0;
  for (const p of d) { const x = p.dot(u), y = p.dot(v); sxx += x * x; sxy += x * y; syy += y * y; }
  let n;
  if (sxx + syy < 1e-18) n = u.clone();
  else {
    // Eigenvector of [[sxx, sxy], [sxy, syy]] for the smaller eigenvalue.
    const tr = sxx + syy, det = sxx * syy - sxy * sxy;
    const lmin = tr / 2 - Math.sqrt(Math.max(tr * tr / 4 - det, 0));
    let ex = sxy, ey = lmin - sxx;
    if (Math.hypot(ex, ey) < 1e-12) { ex = lmin - syy; ey = sxy; }
    if (Math.hypot(ex, ey) < 1e-12) { ex = sxx <= syy ? 1 : 0; ey = sxx <= syy ? 0 : 1; }
    n = u.clone().multiplyScalar(ex).add(v.clone().multiplyScalar(ey)).normalize();
  }
  const tol = Math.sin(THREE.MathUtils.degToRad(tolDeg));
  const planar = d.every((p) => Math.abs(p.dot(n)) <= tol);
  const deg = THREE.MathUtils.radToDeg;
  if (planar) {
    let lo = 0, hi = 0;
    for (const p of d) {
      const q = p.clone().sub(n.clone().multiplyScalar(p.dot(n)));
      const a = Math.atan2(b.clone().cross(q).dot(n), b.dot(q));
      lo = Math.min(lo, a); hi = Math.max(hi, a);
    }
    if (-lo > hi) { n.negate(); [lo, hi] = [-hi, -lo]; }
    return { type: 'hinge', axis: n, min: deg(lo), max: deg(hi) };
  }
  let cone = 0;
  for (const p of d) cone = Math.max(cone, Math.acos(THREE.MathUtils.clamp(p.dot(b), -1, 1)));
  return { type: 'ball', axis: b, min: 0, max: deg(cone) };
}

let active = null;
export function stopFabricate() {
  if (active) { active.stop(); active = null; }
}

const PIECE_COLORS = [0xd9822b, 0x3d8fd1, 0x5fb35f, 0xc94f7c, 0x8c6bc8, 0xd1b73d, 0x48b5b0, 0xb0653c, 0x7a8fa6, 0x9bc23d];
const stlLoader = new STLLoader();
const loadSTL = (url) => new Promise((res, rej) => stlLoader.load(url, res, undefined, (e) => rej(new Error(`${url}: ${e.message || e}`))));

// A WebGL view with orbit controls, framing a box.
class View {
  constructor(canvas) {
    this.canvas = canvas;
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.localClippingEnabled = true;
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xe9ecef);
    lights(this.scene);
    this.camera = new THREE.PerspectiveCamera(35, 1, 0.01, 1000);
    this.controls = new OrbitControls(this.camera, canvas);
    this.frames = 0;
  }
  frame(box, azimuth = 0.6) {
    const size = box.getSize(new THREE.Vector3()), c = box.getCenter(new THREE.Vector3());
    const r = Math.max(size.length() / 2, 1e-6);
    const dist = r / Math.sin(THREE.MathUtils.degToRad(this.camera.fov / 2)) * 0.9;
    this.camera.position.set(c.x + dist * Math.sin(azimuth), c.y + dist * 0.35, c.z + dist * Math.cos(azimuth));
    this.camera.near = dist / 100; this.camera.far = dist * 10;
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(c);
    this.controls.update();
  }
  render() {
    const w = this.canvas.clientWidth, h = this.canvas.clientHeight, pr = this.renderer.getPixelRatio();
    if (this.canvas.width !== Math.floor(w * pr) || this.canvas.height !== Math.floor(h * pr)) {
      this.renderer.setSize(w, h, false);
      this.camera.aspect = w / Math.max(h, 1);
      this.camera.updateProjectionMatrix();
    }
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
    if (++this.frames === 2) this.canvas.dataset.rendered = '1';
  }
  dispose() { this.controls.dispose(); this.renderer.dispose(); }
}

export async function fabricateView(root, name) {
  stopFabricate();
  if (!name) {
    const repo = await getJSON('/api/repo');
    root.replaceChildren(el('h2', { textContent: 'Fabrication' }), el('p', { textContent: 'Fabricate a character:' }),
      el('ul', {}, ...repo.entries.map((e) => el('li', {}, el('a', { href: `#/fabricate/${encodeURIComponent(e.name)}`, textContent: e.name })))));
    return;
  }
  const entry = await getJSON(`/api/repo/${encodeURIComponent(name)}`);
  const canvas = el('canvas', { id: 'fab-canvas' });
  const resultCanvas = el('canvas', { id: 'fab-result-canvas', hidden: true });
  const side = el('div', { className: 'info' });
  root.replaceChildren(el('h2', {}, `Fabricate ${entry.name} `, el('a', { href: `#/creature/${encodeURIComponent(entry.name)}`, className: 'muted', textContent: '(creature view)' })),
    el('div', { className: 'creature fab' }, el('div', {}, canvas, resultCanvas), side));

  // ---- the model: see-through mesh, skeleton, joint spheres ----
  const view = new View(canvas);
  const gltf = await loadEntry(entry.glb);
  const scene = gltf.scene;
  view.scene.add(scene);
  scene.updateMatrixWorld(true);
  scene.traverse((o) => {
    if (!o.isMesh) return;
    const mats = Array.isArray(o.material) ? o.material : [o.material];
    o.material = mats.map((m) => { const c = m.clone(); c.transparent = true; c.opacity = 0.3; c.depthWrite = false; return c; });
    if (o.material.length === 1) o.material = o.material[0];
  });
  const helper = new THREE.SkeletonHelper(scene);
  helper.material.depthTest = false;
  helper.renderOrder = 10;
  view.scene.add(helper);
  const box = new THREE.Box3().setFromObject(scene);
  const height = box.getSize(new THREE.Vector3()).y;
  view.scene.add(new THREE.GridHelper(box.getSize(new THREE.Vector3()).length() * 1.5, 12, 0xaaaaaa, 0xcccccc));
  view.frame(box);

  let bones = [];
  scene.traverse((o) => { if (o.isSkinnedMesh) for (const b of o.skeleton.bones) if (!bones.includes(b)) bones.push(b); });
  const boneSet = new Set(bones);
  const pos = (b) => b.getWorldPosition(new THREE.Vector3());
  // Rest bone direction as fabricate measures it: towards the children, else away from the parent.
  const boneDir = (b) => {
    const p = pos(b), d = new THREE.Vector3();
    for (const c of b.children) if (boneSet.has(c)) d.add(pos(c).sub(p));
    if (d.length() < 1e-9 && boneSet.has(b.parent)) d.copy(p).sub(pos(b.parent));
    if (d.length() < 1e-9) d.set(0, 1, 0);
    return d.normalize();
  };
  const radius = height * 0.06;  // the pin sphere around a joint
  const joints = bones.map((b) => ({ name: b.name, bone: b, centre: pos(b), dir: boneDir(b), pins: [], handles: [] }));
  const byName = new Map(joints.map((j) => [j.name, j]));
  const jointDots = new THREE.Group();
  view.scene.add(jointDots);
  const dotGeo = new THREE.SphereGeometry(radius * 0.18, 12, 8);
  const pinGeo = new THREE.SphereGeometry(radius * 0.16, 16, 10);
  for (const j of joints) {
    const m = new THREE.Mesh(dotGeo, new THREE.MeshBasicMaterial({ color: 0x23272b, depthTest: false }));
    m.position.copy(j.centre);
    m.renderOrder = 11;
    m.userData.joint = j.name;
    jointDots.add(m);
    j.dot = m;
  }
  const shell = new THREE.Mesh(new THREE.SphereGeometry(radius, 24, 16),
    new THREE.MeshBasicMaterial({ color: 0x2f6f9f, transparent: true, opacity: 0.12, depthWrite: false }));
  shell.visible = false;
  const boneLine = new THREE.ArrowHelper(new THREE.Vector3(0, 1, 0), new THREE.Vector3(), radius * 1.3, 0x23272b);
  boneLine.visible = false;
  view.scene.add(shell, boneLine);
  let selected = null;
  let report = null;  // the last run's report

  // ---- side panel ----
  const derived = el('div', { id: 'fab-derived', className: 'muted', textContent: 'select a joint to set pins' });
  const addPin = el('button', { id: 'fab-add-pin', textContent: 'Add pin', disabled: true });
  const clearPins = el('button', { id: 'fab-clear-pins', textContent: 'Clear pins', disabled: true });
  const table = el('table', { className: 'joints', id: 'fab-joints' });
  const hIn = el('input', { type: 'number', id: 'fab-height', value: '160', min: '20', step: '10' });
  const cIn = el('input', { type: 'number', id: 'fab-clearance', value: '0.4', min: '0.1', step: '0.05' });
  const clipSel = el('select', { id: 'fab-clip' }, ...entry.clip_list.map((c) => el('option', { value: c.name, textContent: c.name })));
  const countIn = el('input', { type: 'number', id: 'fab-pose-count', value: '3', min: '1', max: '12' });
  const go = el('button', { id: 'fab-go', textContent: 'Fabricate', disabled: !entry.clip_list.length });
  const cancel = el('button', { id: 'fab-cancel', textContent: 'Cancel', hidden: true });
  const bar = el('progress', { id: 'fab-progress', max: 1, value: 0, hidden: true });
  const msg = el('div', { id: 'fab-message' });
  const results = el('div', { id: 'fab-results' });
  side.append(
    el('h3', { textContent: 'Settings' }),
    el('label', {}, 'height mm ', hIn), el('br'), el('label', {}, 'clearance mm ', cIn), el('br'),
    el('label', {}, 'clip ', clipSel), ' ', el('label', {}, 'poses ', countIn),
    el('h3', { textContent: 'Pins' }),
    el('p', { className: 'muted', textContent: 'Click a joint, add pins and drag them on its sphere: they are the directions its part may leave the body in.' }),
    el('div', {}, addPin, clearPins), derived,
    el('h3', { textContent: 'Joints' }), el('div', { className: 'scroll' }, table),
    el('div', { className: 'toolbar' }, go, cancel, bar), msg, results);

  const fmt = (x, d = 2) => (typeof x === 'number' ? x.toFixed(d) : '');
  function refreshTable() {
    const rows = [el('tr', {}, ...['joint', 'pins', 'from pins', 'kept', 'type', 'ρ', 'r mm', 'reason'].map((t) => el('th', { textContent: t })))];
    const rep = new Map(report ? report.joints.map((j) => [j.name, j]) : []);
    for (const j of joints) {
      const r = rep.get(j.name);
      const t = typeFromPins(j.dir, j.pins);
      const tr = el('tr', { className: (j === selected ? 'sel ' : '') + (r ? (r.kept ? 'kept' : 'removed') : '') },
        el('td', { textContent: j.name }), el('td', { textContent: j.pins.length ? String(j.pins.length) : '' }),
        el('td', { textContent: t ? t.type : '' }), el('td', { textContent: r ? (r.kept ? 'kept' : 'removed') : '' }),
        el('td', { textContent: r && r.type ? r.type + (r.type_from && r.type_from !== 'motion' ? ` (${r.type_from})` : '') : '' }),
        el('td', { textContent: r ? fmt(r.rho, 3) : '' }), el('td', { textContent: r ? fmt(r.kept && r.mechanism_radius_mm !== undefined ? r.mechanism_radius_mm : r.radius_mm, 1) : '' }),
        el('td', { className: 'reason', textContent: r ? r.reason : '' }));
      tr.dataset.joint = j.name;
      tr.addEventListener('click', () => select(j));
      rows.push(tr);
    }
    table.replaceChildren(...rows);
  }
  function showDerived() {
    if (!selected) { derived.textContent = 'select a joint to set pins'; return; }
    const t = typeFromPins(selected.dir, selected.pins);
    derived.dataset.type = t ? t.type : '';
    derived.textContent = !t ? `${selected.name}: no pins (type from the motion)`
      : t.type === 'hinge' ? `${selected.name}: hinge, axis (${t.axis.toArray().map((v) => v.toFixed(2)).join(', ')}), ${t.min.toFixed(0)}° to ${t.max.toFixed(0)}°`
        : `${selected.name}: ball, cone ${t.max.toFixed(0)}°`;
  }
  function placeHandles(j) {
    j.handles.forEach((h, k) => h.position.copy(j.centre).add(j.pins[k].clone().multiplyScalar(radius)));
  }
  function select(j) {
    selected = j;
    shell.visible = boneLine.visible = !!j;
    if (j) {
      shell.position.copy(j.centre);
      boneLine.position.copy(j.centre);
      boneLine.setDirection(j.dir);
    }
    addPin.disabled = clearPins.disabled = !j;
    for (const k of joints) k.dot.material.color.set(k === j ? 0x2f6f9f : 0x23272b);
    refreshTable();
    showDerived();
  }
  addPin.addEventListener('click', () => {
    const j = selected;
    // A new pin 45 degrees off the bone, turned a quarter round per pin so they do not overlap.
    const side0 = new THREE.Vector3(1, 0, 0).cross(j.dir).length() > 0.3 ? new THREE.Vector3(1, 0, 0) : new THREE.Vector3(0, 0, 1);
    const axis = side0.sub(j.dir.clone().multiplyScalar(side0.dot(j.dir))).normalize();
    axis.applyAxisAngle(j.dir, (Math.PI / 2) * j.pins.length);
    j.pins.push(j.dir.clone().applyAxisAngle(axis, Math.PI / 4));
    const h = new THREE.Mesh(pinGeo, new THREE.MeshStandardMaterial({ color: 0xe0402a, depthTest: false }));
    h.renderOrder = 12;
    h.userData = { joint: j.name, pin: j.pins.length - 1 };
    j.handles.push(h);
    view.scene.add(h);
    placeHandles(j);
    refreshTable(); showDerived();
  });
  clearPins.addEventListener('click', () => {
    for (const h of selected.handles) view.scene.remove(h);
    selected.handles = []; selected.pins = [];
    refreshTable(); showDerived();
  });

  // ---- dragging: a click on a joint selects it; a pin handle follows the pointer on its sphere ----
  const ray = new THREE.Raycaster();
  const ndc = (ev) => {
    const r = canvas.getBoundingClientRect();
    return new THREE.Vector2(((ev.clientX - r.left) / r.width) * 2 - 1, -((ev.clientY - r.top) / r.height) * 2 + 1);
  };
  let drag = null;
  canvas.addEventListener('pointerdown', (ev) => {
    ray.setFromCamera(ndc(ev), view.camera);
    const handles = joints.flatMap((j) => j.handles);
    const hit = ray.intersectObjects(handles, false)[0];
    if (hit) {
      drag = hit.object.userData;
      view.controls.enabled = false;
      canvas.setPointerCapture(ev.pointerId);
      return;
    }
    const dot = ray.intersectObjects(jointDots.children, false)[0];
    if (dot) select(byName.get(dot.object.userData.joint));
  });
  canvas.addEventListener('pointermove', (ev) => {
    if (!drag) return;
    const j = byName.get(drag.joint);
    ray.setFromCamera(ndc(ev), view.camera);
    const p = new THREE.Vector3();
    // On the sphere where the ray meets it; off the sphere, the closest point of its silhouette.
    if (!ray.ray.intersectSphere(new THREE.Sphere(j.centre, radius), p)) ray.ray.closestPointToPoint(j.centre, p);
    const d = p.sub(j.centre);
    if (d.length() < 1e-9) return;
    j.pins[drag.pin] = d.normalize();
    placeHandles(j);
    showDerived();
  });
  const endDrag = () => {
    if (!drag) return;
    drag = null;
    view.controls.enabled = true;
    refreshTable();
  };
  canvas.addEventListener('pointerup', endDrag);
  canvas.addEventListener('pointercancel', endDrag);

  // ---- fabricate ----
  const result = new View(resultCanvas);
  const resultGroup = new THREE.Group();
  resultGroup.rotation.x = -Math.PI / 2;  // the print files are +Z up
  result.scene.add(resultGroup);
  let jobId = null;
  cancel.addEventListener('click', () => { if (jobId) cancelJob(jobId).catch((e) => { msg.textContent = e.message; }); });
  go.addEventListener('click', async () => {
    const pins = {};
    for (const j of joints) if (j.pins.length) pins[j.name] = j.pins.map((p) => p.toArray());
    const body = { name: entry.name, clip: clipSel.value, pose_count: Number(countIn.value),
      height_mm: Number(hIn.value), clearance_mm: Number(cIn.value), pins };
    go.disabled = true; cancel.hidden = false; bar.hidden = false; bar.value = 0;
    msg.className = ''; msg.textContent = 'queued';
    try {
      const { job } = await sendJSON('POST', '/api/fabricate', body);
      jobId = job;
      const end = await waitForJob(job, (s) => { bar.value = s.progress || 0; msg.textContent = `${s.state}: ${s.step || ''}`; });
      if (end.state === 'done') { msg.textContent = 'done'; await showResult(end.result); }
      else { msg.className = 'error'; msg.textContent = end.state === 'failed' ? end.error.message : end.state; }
      msg.dataset.state = end.state;
    } catch (e) {
      msg.className = 'error'; msg.textContent = e.message; msg.dataset.state = 'refused';
    } finally {
      go.disabled = false; cancel.hidden = true; jobId = null;
    }
  });

  async function showResult(res) {
    report = res.report;
    refreshTable();
    resultGroup.clear();
    resultCanvas.hidden = false;
    const pieces = new THREE.Group(), posesG = [];
    const meshes = await Promise.all(res.files.pieces.map((p) => loadSTL(p.url)));
    meshes.forEach((g, i) => {
      g.computeVertexNormals();
      pieces.add(new THREE.Mesh(g, new THREE.MeshStandardMaterial({ color: PIECE_COLORS[i % PIECE_COLORS.length], roughness: 0.6 })));
    });
    resultGroup.add(pieces);
    // The poses: the assembled figure cut away along x so the carved interior shows, the support
    // polygon on the ground, the centre of mass (and its target) with a plumb line.
    const cut = new THREE.Plane(new THREE.Vector3(-1, 0, 0), 0);
    const poseMeshes = await Promise.all(res.files.poses.map((p) => loadSTL(p.url)));
    report.poses.forEach((p, k) => {
      const g = new THREE.Group();
      const geo = poseMeshes[k];
      geo.computeVertexNormals();
      g.add(new THREE.Mesh(geo, new THREE.MeshStandardMaterial({ color: 0xbfae95, roughness: 0.7, side: THREE.DoubleSide, clippingPlanes: [cut] })));
      const poly = p.support_polygon_mm.map(([x, y]) => new THREE.Vector3(x, y, 0.2));
      if (poly.length) g.add(new THREE.LineLoop(new THREE.BufferGeometry().setFromPoints(poly), new THREE.LineBasicMaterial({ color: 0x1f8f3a, depthTest: false })));
      const com = new THREE.Vector3(...p.after.com_mm);
      const ball = new THREE.Mesh(new THREE.SphereGeometry(report.height_mm * 0.02, 16, 10), new THREE.MeshBasicMaterial({ color: 0xd02020, depthTest: false }));
      ball.position.copy(com);
      ball.renderOrder = 5;
      const target = new THREE.Mesh(new THREE.SphereGeometry(report.height_mm * 0.012, 12, 8), new THREE.MeshBasicMaterial({ color: 0x1f8f3a, depthTest: false }));
      target.position.set(p.target_com_xy_mm[0], p.target_com_xy_mm[1], 0.2);
      g.add(ball, target, new THREE.Line(new THREE.BufferGeometry().setFromPoints([com, new THREE.Vector3(com.x, com.y, 0)]), new THREE.LineBasicMaterial({ color: 0xd02020, depthTest: false })));
      g.visible = false;
      posesG.push(g);
      resultGroup.add(g);
    });
    const views = [{ label: 'pieces', g: pieces }, ...report.poses.map((p, k) => ({ label: `pose ${p.index}`, g: posesG[k] }))];
    const buttons = views.map((v, i) => {
      const b = el('button', { textContent: v.label });
      b.dataset.resultView = String(i);
      b.addEventListener('click', () => {
        views.forEach((w, k) => { w.g.visible = k === i; buttons[k].classList.toggle('playing', k === i); });
        if (i > 0) showPoseInfo(report.poses[i - 1]);
        else poseInfo.textContent = `${report.pieces.length} pieces, ${report.pieces.reduce((s, q) => s + q.volume_mm3, 0).toFixed(0)} mm³`;
      });
      return b;
    });
    const poseInfo = el('p', { id: 'fab-pose-info' });
    const showPoseInfo = (p) => {
      poseInfo.textContent = `${p.name}: margin ${p.before.margin_mm.toFixed(1)} → ${p.after.margin_mm.toFixed(1)} mm, tilt ${p.tilt_to_rest_deg.toFixed(1)}°`;
    };
    resultGroup.updateMatrixWorld(true);
    result.frame(new THREE.Box3().setFromObject(pieces));
    const c = report.carving, m = report.measured;
    const link = (href, text) => el('li', {}, el('a', { href, download: href.split('/').pop(), textContent: text }));
    results.replaceChildren(
      el('h3', { textContent: 'Result' }), el('div', {}, ...buttons), poseInfo,
      el('p', { textContent: `carved ${c.carved_volume_mm3.toFixed(0)} mm³ (${c.carved_voxels} voxels of ${c.voxel_mm.toFixed(2)} mm); min clearance ${fmt(m.min_clearance_mm)} mm, min wall ${fmt(m.min_wall_mm)} mm` }),
      el('p', { className: 'muted', textContent: 'Poses are cut away at x = 0 to show the carved interior; red: centre of mass, green: support polygon and target.' }),
      el('h3', { textContent: 'Downloads' }),
      el('ul', { id: 'fab-downloads' },
        link(res.files.print_3mf, 'print.3mf'), link(res.files.glb, `${entry.name}.glb`), link(res.files.report, 'report.json'),
        ...res.files.pieces.map((p) => link(p.url, `pieces/${p.url.split('/').pop()}`)),
        ...res.files.poses.map((p) => link(p.url, `poses/${p.url.split('/').pop()}`))));
    buttons[0].click();
    resultCanvas.dataset.pieces = String(meshes.length);
  }

  refreshTable();
  let running = true;
  const loop = () => {
    if (!running) return;
    view.render();
    if (!resultCanvas.hidden) result.render();
    requestAnimationFrame(loop);
  };
  // For the browser test: where a pin handle is on the page.
  window.__chimeraFab = {
    handleAt(jointName, k) {
      const j = byName.get(jointName);
      if (!j || !j.handles[k]) return null;
      const p = j.handles[k].getWorldPosition(new THREE.Vector3()).project(view.camera);
      const r = canvas.getBoundingClientRect();
      return { x: r.left + (p.x + 1) / 2 * r.width, y: r.top + (1 - p.y) / 2 * r.height };
    },
    jointAt(jointName) {
      const j = byName.get(jointName);
      if (!j) return null;
      const p = j.centre.clone().project(view.camera);
      const r = canvas.getBoundingClientRect();
      return { x: r.left + (p.x + 1) / 2 * r.width, y: r.top + (1 - p.y) / 2 * r.height, radius_px: null };
    },
    pins(jointName) { const j = byName.get(jointName); return j ? j.pins.map((p) => p.toArray()) : null; },
  };
  active = { stop: () => { running = false; view.dispose(); result.dispose(); delete window.__chimeraFab; } };
  requestAnimationFrame(loop);
}
