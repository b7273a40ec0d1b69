// SPDX-License-Identifier: GPL-3.0-or-later
// The studio in a real browser: Debian's chromium, headless, driven by playwright-core (pinned in
// web/package-lock.json). Starts `chimera serve` on a free loopback port over a repository of three
// bundled characters, adds a fourth through the upload form, checks that the four thumbnails
// render (pixel variance of screenshots), picks them (and that the pick survives a reload), evolves
// twice (12 non-blank suggestions, two selected, the lineage of generation 2), opens a creature, plays a clip (frames differ), toggles the skeleton and the parts (the image changes),
// switches the Fox to a trot (an animate job; the new clip appears and plays).
//
// usage: node e2e.mjs --exe CHIMERA --data DATA_DIR --web WEB_DIR --out ARTIFACT_DIR [--browser PATH] [--slowdown N]
// --slowdown multiplies every time limit (4 for a sanitized chimera, which runs several times slower).
// Prints one JSON line with what it measured; exit 0 when every check passed.
import { spawn, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import readline from 'node:readline';

const args = Object.fromEntries(process.argv.slice(2).reduce((acc, a, i, all) => {
  if (a.startsWith('--')) acc.push([a.slice(2), all[i + 1]]);
  return acc;
}, []));
for (const k of ['exe', 'data', 'web', 'out'])
  if (!args[k]) { console.error(`e2e: missing --${k}`); process.exit(2); }
const browserPath = args.browser || '/usr/bin/chromium';
const slow = Math.max(1, Number(args.slowdown) || 1);
const { chromium } = await import(path.join(path.resolve(args.web), 'node_modules', 'playwright-core', 'index.mjs'));

fs.mkdirSync(args.out, { recursive: true });
const scratch = fs.mkdtempSync(path.join(os.tmpdir(), 'chimera-e2e-'));
const repo = path.join(scratch, 'repo');
const report = { checks: [] };
let server = null, context = null;

function check(name, ok, detail = {}) {
  report.checks.push({ name, ok: !!ok, ...detail });
  if (!ok) throw new Error(`${name} failed: ${JSON.stringify(detail)}`);
}

async function startServer() {
  server = spawn(args.exe, ['serve', '--repo', repo, '--port', '0', '--json', '--web', args.web], { stdio: ['ignore', 'pipe', 'pipe'] });
  let stderr = '';
  server.stderr.on('data', (d) => { stderr += d; });
  const lines = readline.createInterface({ input: server.stdout });
  return await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`chimera serve did not start: ${stderr}`)), 30000 * slow);
    server.on('exit', (code) => reject(new Error(`chimera serve exited with ${code}: ${stderr}`)));
    lines.once('line', (l) => { clearTimeout(timer); resolve(JSON.parse(l).url); });
  });
}

// Pixel statistics of a PNG screenshot, decoded by the browser itself.
async function pngStats(page, png, other = null) {
  return await page.evaluate(async ([a, b]) => {
    const decode = async (b64) => {
      const img = await createImageBitmap(await (await fetch(`data:image/png;base64,${b64}`)).blob());
      const c = new OffscreenCanvas(img.width, img.height);
      const g = c.getContext('2d');
      g.drawImage(img, 0, 0);
      return g.getImageData(0, 0, img.width, img.height).data;
    };
    const p = await decode(a);
    let sum = 0, sum2 = 0;
    const n = p.length / 4;
    for (let i = 0; i < p.length; i += 4) {
      const y = 0.299 * p[i] + 0.587 * p[i + 1] + 0.114 * p[i + 2];
      sum += y; sum2 += y * y;
    }
    const out = { variance: sum2 / n - (sum / n) ** 2 };
    if (b) {
      const q = await decode(b);
      let changed = 0;
      for (let i = 0; i < Math.min(p.length, q.length); i += 4)
        if (Math.abs(p[i] - q[i]) + Math.abs(p[i + 1] - q[i + 1]) + Math.abs(p[i + 2] - q[i + 2]) > 24) ++changed;
      out.changed = changed / n;
    }
    return out;
  }, [png.toString('base64'), other ? other.toString('base64') : null]);
}

try {
  // Three characters by the command line; the fourth goes through the browser's upload form.
  const ingest = spawnSync(args.exe, ['ingest', '--quiet', '--repo', repo,
    path.join(args.data, 'fox', 'Fox.glb'), path.join(args.data, 'cesium_man', 'CesiumMan.glb'),
    path.join(args.data, 'snoutx10k', 'snoutx10k.iqm')], { encoding: 'utf8' });
  check('cli ingest', ingest.status === 0, { stderr: ingest.stderr });

  const url = await startServer();
  const profile = fs.mkdtempSync(path.join(scratch, 'profile-'));
  context = await chromium.launchPersistentContext(profile, {
    executablePath: browserPath,
    headless: true,
    viewport: { width: 1280, height: 900 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
           '--disable-background-networking', '--disable-component-update', '--disable-sync',
           // WebGL without a GPU: Chromium's software rasterizer, refused unless asked for.
           '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  const page = context.pages()[0] || await context.newPage();
  page.setDefaultTimeout(30000 * slow);
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  // Nothing but the studio itself: a request elsewhere would mean a CDN or a leak.
  const foreign = [];
  page.on('request', (r) => { if (!r.url().startsWith(url) && !r.url().startsWith('data:') && !r.url().startsWith('blob:')) foreign.push(r.url()); });

  await page.goto(`${url}#/repo`);
  await page.waitForFunction(() => document.querySelectorAll('canvas[data-rendered="1"]').length === 3, null, { timeout: 60000 * slow });

  await page.setInputFiles('#upload-file', path.join(args.data, 'rigged_figure', 'RiggedFigure.glb'));
  await page.click('#upload-go');
  await page.waitForFunction(() => /added RiggedFigure/.test(document.getElementById('upload-message')?.textContent || ''), null, { timeout: 120000 * slow });
  await page.waitForFunction(() => document.querySelectorAll('canvas[data-rendered="1"]').length === 4, null, { timeout: 60000 * slow });
  await page.waitForTimeout(500);

  const names = await page.$$eval('canvas[data-name]', (cs) => cs.map((c) => c.dataset.name));
  check('four entries', names.length === 4 && names.includes('RiggedFigure'), { names });
  const thumbs = {};
  for (const n of names) {
    const shot = await page.locator(`canvas[data-name="${n}"]`).screenshot();
    thumbs[n] = (await pngStats(page, shot)).variance;
  }
  // A blank canvas (no WebGL, nothing drawn) has one colour: variance 0.
  check('thumbnails non-blank', Object.values(thumbs).every((v) => v > 20), { variance: thumbs });

  for (const n of names) await page.check(`input[data-pick="${n}"]`);
  await page.waitForFunction(() => /4 picked/.test(document.getElementById('picked-count').textContent));
  await page.waitForTimeout(300);
  await page.screenshot({ path: path.join(args.out, 'studio_repository.png') });
  await page.reload();
  await page.waitForFunction(() => document.querySelectorAll('input[data-pick]').length === 4);
  const kept = await page.$$eval('input[data-pick]', (bs) => bs.filter((b) => b.checked).length);
  check('pick survives a reload', kept === 4, { kept });

  // Evolution (the steps 3 and 4): evolve from the four picks, wait for 12 rendered
  // suggestions, select two, evolve again, and check the lineage.
  await page.click('header nav a[data-view="evolve"]');
  await page.waitForSelector('#evolve-go');
  await page.fill('#evolve-count', '12');
  let t0 = Date.now();
  await page.click('#evolve-go', { timeout: 120000 * slow });
  const evolved = async (generation) => {
    await page.waitForFunction((g) => document.getElementById('view').dataset.generation === String(g) &&
      document.querySelectorAll('#evolve-grid canvas[data-rendered="1"]').length === 12, generation, { timeout: 300000 * slow });
    await page.waitForTimeout(500);
  };
  await evolved(1);
  report.evolve_seconds = [(Date.now() - t0) / 1000];
  const evo1 = await page.evaluate(() => fetch('/api/evolution').then((r) => r.json()));
  check('12 suggestions', evo1.suggestions.length === 12 && evo1.generation === 1, { n: evo1.suggestions.length });
  const cards = await page.$$eval('#evolve-grid canvas[data-id]', (cs) => cs.map((c) => c.dataset.id));
  const sugVar = {};
  for (const id of cards) {
    const shot = await page.locator(`#evolve-grid canvas[data-id="${id}"]`).screenshot();
    sugVar[id] = Math.round((await pngStats(page, shot)).variance);
  }
  check('suggestions non-blank', cards.length === 12 && Object.values(sugVar).every((v) => v > 20), { variance: sugVar });
  // Hovering plays the suggestion's clip (the turntable alone turns it too, so compare with the flag).
  await page.hover(`#evolve-grid canvas[data-id="${cards[0]}"]`);
  check('hover animates', await page.$eval(`#evolve-grid canvas[data-id="${cards[0]}"]`, (c) => c.dataset.playing === '1'));
  const picks2 = [Number(cards[1]), Number(cards[2])];
  for (const id of picks2) await page.click(`#evolve-grid canvas[data-id="${id}"]`);
  await page.waitForFunction(() => /2 selected/.test(document.getElementById('evolve-selected').textContent));
  await page.waitForTimeout(300);
  await page.screenshot({ path: path.join(args.out, 'studio_evolution_gen1.png'), fullPage: true });
  // The selection is the server's: it survives a reload.
  await page.reload();
  await page.waitForFunction(() => document.querySelectorAll('#evolve-grid .card.selected').length === 2, null, { timeout: 60000 * slow });
  check('selection survives a reload', true);
  // The job may finish before a poll would see its progress bar, so record the bar and the Cancel
  // button being shown as it happens.
  await page.evaluate(() => {
    window.__evolveShown = { bar: false, cancel: false };
    const watch = (id, key) => {
      const e = document.getElementById(id);
      const look = () => { if (e && !e.hidden) window.__evolveShown[key] = true; };
      new MutationObserver(look).observe(e, { attributes: true });
    };
    watch('evolve-progress', 'bar');
    watch('evolve-cancel', 'cancel');
  });
  t0 = Date.now();
  await page.click('#evolve-go', { timeout: 120000 * slow });
  await page.waitForFunction(() => window.__evolveShown.bar && window.__evolveShown.cancel, null, { timeout: 60000 * slow })
    .catch(() => {});
  check('evolve shows progress and cancel', await page.evaluate(() => window.__evolveShown.bar && window.__evolveShown.cancel));
  await evolved(2);
  report.evolve_seconds.push((Date.now() - t0) / 1000);
  const evo2 = await page.evaluate(() => fetch('/api/evolution').then((r) => r.json()));
  const gen2 = evo2.suggestions;
  const fromPicks = gen2.filter((s) => s.parents.some((p) => picks2.includes(p))).length;
  const usedPicks = new Set(gen2.flatMap((s) => s.parents).filter((p) => picks2.includes(p)));
  const steered = evo2.generations.find((g) => g.generation === 2);
  check('lineage: generation 2 descends from the two selected', gen2.length === 12 && fromPicks >= 6 &&
        usedPicks.size === 2 && JSON.stringify(steered.selected_before) === JSON.stringify(picks2.slice().sort((a, b) => a - b)),
        { fromPicks, usedPicks: [...usedPicks], selected_before: steered.selected_before });
  const tree = await page.evaluate(() => ({
    generations: [...document.querySelectorAll('#lineage g.generation')].map((g) => Number(g.dataset.generation)),
    steered: [...document.querySelectorAll('#lineage .node.steered')].map((n) => Number(n.dataset.id)),
    edges: document.querySelectorAll('#lineage path.edge').length,
    bars: document.querySelectorAll('#diversity rect.bar').length,
  }));
  check('lineage tree shows 2 generations', tree.generations.filter((g) => g > 0).length === 2 &&
        picks2.every((p) => tree.steered.includes(p)) && tree.edges >= 24 && tree.bars === 2, tree);
  await page.screenshot({ path: path.join(args.out, 'studio_evolution.png'), fullPage: true });
  // A suggestion opens in the creature view.
  await page.click(`#evolve-grid .card[data-id="${gen2[0].id}"] a`);
  await page.waitForSelector('#creature-canvas[data-rendered="1"]', { timeout: 60000 * slow });
  await page.waitForTimeout(300);
  check('suggestion opens as a creature', (await pngStats(page, await page.locator('#creature-canvas').screenshot())).variance > 20);
  await page.evaluate(() => { location.hash = '#/repo'; });
  await page.waitForSelector('a[href="#/creature/Fox"]', { timeout: 60000 * slow });

  // Creature view of the fox: a clip plays, the skeleton and the parts show.
  await page.click('a[href="#/creature/Fox"]');
  await page.waitForSelector('#creature-canvas[data-rendered="1"]', { timeout: 60000 * slow });
  const canvas = page.locator('#creature-canvas');
  await page.waitForTimeout(300);
  const rest = await canvas.screenshot();
  check('creature non-blank', (await pngStats(page, rest)).variance > 20);
  await page.click('button[data-clip="0"]');
  await page.waitForTimeout(400);
  const f1 = await canvas.screenshot();
  await page.waitForTimeout(400);
  const f2 = await canvas.screenshot();
  const anim = await pngStats(page, f1, f2);
  check('clip plays (frames differ)', anim.changed > 0.002, anim);
  await page.screenshot({ path: path.join(args.out, 'studio_creature.png') });
  await page.click('button[data-clip="0"]');  // stop: back to the rest pose, a still image
  await page.waitForTimeout(300);
  const still = await canvas.screenshot();
  await page.check('#toggle-skeleton');
  await page.waitForTimeout(300);
  const skel = await canvas.screenshot();
  const skelDiff = await pngStats(page, still, skel);
  check('skeleton shows', skelDiff.changed > 0.0005, skelDiff);
  await page.check('#toggle-parts');
  await page.waitForTimeout(300);
  const parts = await canvas.screenshot();
  const partsDiff = await pngStats(page, skel, parts);
  check('parts colour the surface', partsDiff.changed > 0.01, partsDiff);
  await page.screenshot({ path: path.join(args.out, 'studio_creature_parts.png') });
  // Motion: a trot as an animate job; the new glb replaces the Fox and its clip plays first.
  const motionT0 = Date.now();
  await page.uncheck('#toggle-parts');
  await page.uncheck('#toggle-skeleton');
  const bvhOptions = await page.locator('#motion-bvh option').count();
  await page.click('button[data-motion="trot"]');
  await page.waitForSelector('#motion[data-state="done"], #motion[data-state="failed"]', { timeout: 60000 * slow });
  const motion = await page.evaluate(() => ({
    state: document.querySelector('#motion').dataset.state, msg: document.querySelector('#motion-msg').textContent,
    first: document.querySelector('#clip-buttons button[data-clip="0"]')?.textContent,
    playing: document.querySelector('#creature-canvas').dataset.clip,
    download: document.querySelector('#motion-download').getAttribute('href') || '',
  }));
  check('motion: trot job done, its clip first and playing', motion.state === 'done' && motion.first === 'trot' &&
        motion.playing === '0' && /^\/api\/animation\/[0-9a-f]{16}\/Fox\.glb$/.test(motion.download) && bvhOptions >= 2,
  { ...motion, bvhOptions });
  await page.waitForTimeout(300);
  const t1 = await canvas.screenshot();
  await page.waitForTimeout(300);
  const t2 = await canvas.screenshot();
  const trot = await pngStats(page, t1, t2);
  check('motion: the trot plays (frames differ)', trot.changed > 0.002, trot);
  await page.screenshot({ path: path.join(args.out, 'studio_creature_motion.png') });
  report.motion_seconds = (Date.now() - motionT0) / 1000;

  report.fabricate = await (await import('./e2e_fabricate.mjs')).fabricateSteps(page, url, { check, out: args.out, scratch, docs: args.docs || null, slow });
  check('no page errors', errors.length === 0, { errors });
  check('no foreign requests', foreign.length === 0, { foreign });
  report.ok = true;
} catch (e) {
  report.ok = false;
  report.error = e.message;
} finally {
  if (context) await context.close().catch(() => {});
  if (server) server.kill('SIGTERM');
  fs.rmSync(scratch, { recursive: true, force: true });
}
console.log(JSON.stringify(report));
process.exit(report.ok ? 0 : 1);
