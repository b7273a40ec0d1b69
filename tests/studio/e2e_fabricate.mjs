// SPDX-License-Identifier: GPL-3.0-or-later
// The studio's fabrication view in the browser (issue 8, steps 6 and 7): from the Fox's creature
// view open its fabrication view, add pins on the tail and drag them (the derived type follows),
// fabricate at 160 mm with the Survey clip, wait for the pieces, download the 3MF through the
// page, and check the 3MF: a zip holding a 3D model whose every shell is closed (each edge in
// exactly two triangles, once in each direction) with a non-zero volume, and a positive volume per
// object. Called by e2e.mjs with its page; also usable on its own page and URL.
import fs from 'node:fs';
import path from 'node:path';
import zlib from 'node:zlib';

// The files of a zip archive (stored or deflated entries), from its central directory.
export function unzip(buf) {
  let eocd = -1;
  for (let i = buf.length - 22; i >= Math.max(0, buf.length - 65557); --i)
    if (buf.readUInt32LE(i) === 0x06054b50) { eocd = i; break; }
  if (eocd < 0) throw new Error('not a zip: no end of central directory');
  const count = buf.readUInt16LE(eocd + 10);
  let p = buf.readUInt32LE(eocd + 16);
  const files = new Map();
  for (let k = 0; k < count; ++k) {
    if (buf.readUInt32LE(p) !== 0x02014b50) throw new Error('bad zip central directory');
    const method = buf.readUInt16LE(p + 10), csize = buf.readUInt32LE(p + 20), usize = buf.readUInt32LE(p + 24);
    const nlen = buf.readUInt16LE(p + 28), elen = buf.readUInt16LE(p + 30), clen = buf.readUInt16LE(p + 32);
    const local = buf.readUInt32LE(p + 42);
    const name = buf.toString('utf8', p + 46, p + 46 + nlen);
    if (buf.readUInt32LE(local) !== 0x04034b50) throw new Error(`bad local header for ${name}`);
    const start = local + 30 + buf.readUInt16LE(local + 26) + buf.readUInt16LE(local + 28);
    const raw = buf.subarray(start, start + csize);
    const data = method === 0 ? Buffer.from(raw) : method === 8 ? zlib.inflateRawSync(raw) : null;
    if (!data) throw new Error(`${name}: unsupported zip method ${method}`);
    if (data.length !== usize) throw new Error(`${name}: size ${data.length} != ${usize}`);
    files.set(name, data);
    p += 46 + nlen + elen + clen;
  }
  return files;
}

// Every object of a 3MF model: closed shells, consistent orientation, volumes.
export function check3mf(buf) {
  const files = unzip(buf);
  const out = { files: [...files.keys()], objects: [] };
  const rels = files.get('_rels/.rels');
  if (!rels || !files.has('[Content_Types].xml')) throw new Error('3MF without [Content_Types].xml or _rels/.rels');
  const target = /Target="\/?([^"]+)"/.exec(rels.toString('utf8'));
  const modelName = target ? target[1] : '3D/3dmodel.model';
  const xml = files.get(modelName);
  if (!xml) throw new Error(`3MF: the model part ${modelName} is missing`);
  const text = xml.toString('utf8');
  const objRe = /<object\b([^>]*)>([\s\S]*?)<\/object>/g;
  for (let m; (m = objRe.exec(text));) {
    const id = (/id="([^"]+)"/.exec(m[1]) || [])[1];
    const V = [], F = [];
    for (const v of m[2].matchAll(/<vertex\b[^>]*\bx="([^"]+)"[^>]*\by="([^"]+)"[^>]*\bz="([^"]+)"/g)) V.push([+v[1], +v[2], +v[3]]);
    for (const t of m[2].matchAll(/<triangle\b[^>]*\bv1="(\d+)"[^>]*\bv2="(\d+)"[^>]*\bv3="(\d+)"/g)) F.push([+t[1], +t[2], +t[3]]);
    const o = { id, vertices: V.length, triangles: F.length, problems: [] };
    if (!F.length) o.problems.push('no triangles');
    // Directed edges: each once; its reverse once (so every undirected edge in two triangles).
    const directed = new Map();
    const key = (a, b) => a * 4294967296 + b;
    for (const [a, b, c] of F) {
      if (Math.max(a, b, c) >= V.length) { o.problems.push('index out of range'); break; }
      for (const [u, v] of [[a, b], [b, c], [c, a]]) directed.set(key(u, v), (directed.get(key(u, v)) || 0) + 1);
    }
    let repeated = 0, open = 0;
    for (const [k, n] of directed) {
      if (n !== 1) ++repeated;
      const u = Math.floor(k / 4294967296), v = k % 4294967296;
      if (!directed.has(key(v, u))) ++open;
    }
    if (repeated) o.problems.push(`${repeated} directed edges used twice (inconsistent orientation or a non-manifold edge)`);
    if (open) o.problems.push(`${open} edges without their opposite (open boundary)`);
    // Shells: components of triangles through shared vertices; signed volume of each.
    const parent = V.map((_, i) => i);
    const find = (i) => { while (parent[i] !== i) { parent[i] = parent[parent[i]]; i = parent[i]; } return i; };
    for (const [a, b, c] of F) { parent[find(b)] = find(a); parent[find(c)] = find(a); }
    const shells = new Map();
    for (const [a, b, c] of F) {
      const r = find(a);
      const s = shells.get(r) || { volume: 0, triangles: 0, lo: [Infinity, Infinity, Infinity], hi: [-Infinity, -Infinity, -Infinity] };
      const [p, q, w] = [V[a], V[b], V[c]];
      s.volume += (p[0] * (q[1] * w[2] - q[2] * w[1]) - p[1] * (q[0] * w[2] - q[2] * w[0]) + p[2] * (q[0] * w[1] - q[1] * w[0])) / 6;
      s.triangles += 1;
      for (const x of [p, q, w]) for (let d = 0; d < 3; ++d) { s.lo[d] = Math.min(s.lo[d], x[d]); s.hi[d] = Math.max(s.hi[d], x[d]); }
      shells.set(r, s);
    }
    o.shells = [...shells.values()].map((s) => ({ volume_mm3: s.volume, triangles: s.triangles, lo: s.lo, hi: s.hi }));
    o.volume_mm3 = o.shells.reduce((t, s) => t + s.volume_mm3, 0);
    const outer = o.shells.filter((s) => s.volume_mm3 > 0);
    for (const s of o.shells) {
      if (!(Math.abs(s.volume_mm3) > 1e-6)) o.problems.push(`a shell of ${s.triangles} triangles has no volume`);
      // A negative shell is a cavity: it must lie inside a positive one.
      if (s.volume_mm3 < 0 && !outer.some((t) => t.volume_mm3 > -s.volume_mm3 && [0, 1, 2].every((d) => t.lo[d] <= s.lo[d] && s.hi[d] <= t.hi[d])))
        o.problems.push(`an inside-out shell (${s.volume_mm3.toFixed(1)} mm^3) not inside any other`);
    }
    if (!(o.volume_mm3 > 0)) o.problems.push(`object volume ${o.volume_mm3} is not positive`);
    o.positive_shells = outer.length;
    o.cavities = o.shells.length - outer.length;
    delete o.shells;
    out.objects.push(o);
  }
  if (!out.objects.length) throw new Error('3MF without objects');
  out.items = [...text.matchAll(/<item\b[^>]*objectid="([^"]+)"/g)].map((m) => m[1]);
  return out;
}

// page: a playwright page of the studio at base (with the Fox in its repository); opts.check(name,
// ok, detail) records a check (and throws on failure), opts.out: artifact directory, opts.docs:
// where docs/studio_fabrication.png goes (optional), opts.scratch: where the download goes.
export async function fabricateSteps(page, base, { check, out, docs = null, scratch = out, joint = 'b_Tail01_012', slow = 1 } = {}) {
  await page.goto(`${base.replace(/\/$/, '')}/#/creature/Fox`);
  await page.waitForSelector('#creature-canvas[data-rendered="1"]', { timeout: 60000 * slow });
  await page.click('#to-fabricate');
  await page.waitForSelector('#fab-canvas[data-rendered="1"]', { timeout: 60000 * slow });
  check('fabrication view opens from the creature view', page.url().endsWith('#/fabricate/Fox'), { url: page.url() });

  // Pins on the tail: one pin is always a hinge (bone and pin span a plane); a second pin a
  // quarter turn round the bone leaves that plane, which makes a ball.
  await page.click(`#fab-joints tr[data-joint="${joint}"]`);
  await page.click('#fab-add-pin');
  const one = await page.getAttribute('#fab-derived', 'data-type');
  await page.click('#fab-add-pin');
  const two = await page.getAttribute('#fab-derived', 'data-type');
  check('derived type follows the pins', one === 'hinge' && two === 'ball', { one, two });

  // Drag the second pin by the mouse: its direction changes and stays a unit vector.
  const before = await page.evaluate((j) => window.__chimeraFab.pins(j), joint);
  const h = await page.evaluate((j) => window.__chimeraFab.handleAt(j, 1), joint);
  const c = await page.evaluate((j) => window.__chimeraFab.jointAt(j), joint);
  await page.mouse.move(h.x, h.y);
  await page.mouse.down();
  // Towards the joint's centre on screen and beyond a little: the pin swings round the sphere.
  for (let s = 1; s <= 8; ++s) await page.mouse.move(h.x + (c.x - h.x) * s * 0.08, h.y + (c.y - h.y) * s * 0.08 - s * 2);
  await page.mouse.up();
  const after = await page.evaluate((j) => window.__chimeraFab.pins(j), joint);
  const moved = Math.hypot(...after[1].map((v, i) => v - before[1][i]));
  const norm = Math.hypot(...after[1]);
  const third = await page.getAttribute('#fab-derived', 'data-type');
  check('dragging moves the pin', moved > 0.05 && Math.abs(norm - 1) < 1e-6 && Math.hypot(...after[0].map((v, i) => v - before[0][i])) < 1e-12,
    { before, after, moved, derived: third });

  await page.fill('#fab-height', '160');
  await page.selectOption('#fab-clip', 'Survey');
  await page.click('#fab-go');
  // The Cancel button and the progress bar show while the job runs.
  const running = await page.isVisible('#fab-cancel');
  await page.waitForSelector('#fab-message[data-state]', { timeout: 300000 * slow });
  const state = await page.getAttribute('#fab-message', 'data-state');
  check('fabricate job done', state === 'done', { state, message: await page.textContent('#fab-message'), cancel_shown: running });
  await page.waitForSelector('#fab-result-canvas[data-rendered="1"]', { timeout: 60000 * slow });
  const pieces = Number(await page.getAttribute('#fab-result-canvas', 'data-pieces'));
  const row = await page.textContent(`#fab-joints tr[data-joint="${joint}"]`);
  await page.waitForTimeout(400);
  await page.screenshot({ path: path.join(out, 'studio_fabrication.png'), fullPage: true });
  if (docs) fs.copyFileSync(path.join(out, 'studio_fabrication.png'), docs);
  // The server decides the type by the same rule the page shows while dragging.
  check('pieces shown, pinned joint kept with the type its pins give', pieces >= 2 && /kept/.test(row) && row.includes(`${third} (pins)`),
    { pieces, row, derived: third });
  await page.click('button[data-result-view="1"]');
  await page.waitForTimeout(400);
  await page.screenshot({ path: path.join(out, 'studio_fabrication_pose.png'), fullPage: true });

  // The 3MF through the page's own download link.
  const [dl] = await Promise.all([page.waitForEvent('download', { timeout: 60000 * slow }), page.click('#fab-downloads a[href$="/print.3mf"]')]);
  const file = path.join(scratch, 'downloaded_print.3mf');
  await dl.saveAs(file);
  const bytes = fs.readFileSync(file);
  let result = null, error = null;
  try { result = check3mf(bytes); } catch (e) { error = e.message; }
  check('3MF is a zip with a 3D model', !error && result.objects.length >= 1 && result.items.length >= 1,
    { error, bytes: bytes.length, files: result && result.files });
  check('3MF shells are closed, oriented, with volume', result.objects.every((o) => o.problems.length === 0 && o.positive_shells >= pieces),
    { objects: result.objects });
  const links = await page.$$eval('#fab-downloads a', (as) => as.map((a) => a.getAttribute('href')));
  check('download links for the 3MF, the STLs and the glb',
    links.some((l) => l.endsWith('.glb')) && links.filter((l) => /\/pieces\/.*\.stl$/.test(l)).length === pieces && links.some((l) => /\/poses\/pose_\d+\.stl$/.test(l)),
    { links });
  return { pieces, objects: result.objects };
}
