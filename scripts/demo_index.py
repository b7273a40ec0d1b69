#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Writes the demo's one-page summary (out/index.html) to stdout: every generation's thumbnails
with links to its gallery, the chosen creature in a three.js view with its clips, its lineage, and
its print (pieces, poses, 3MF) with the fabrication report. Paths are relative to the demo's
output folder.

Usage: demo_index.py DIR CREATURE_FILE_RELATIVE_TO_DIR
"""
import html
import json
import os
import sys


def esc(x):
    return html.escape(str(x))


def main():
    if len(sys.argv) != 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    root, creature = sys.argv[1], sys.argv[2]
    lineage = json.load(open(os.path.join(root, "evolve", "lineage.json")))
    shapes = {s["id"]: s for s in lineage["shapes"]}
    out = []
    w = out.append
    w("<!doctype html><html><head><meta charset='utf-8'><title>chimera demo</title>")
    w("<style>body{font-family:sans-serif;margin:2em;max-width:70em}img{width:128px;height:128px;border:1px solid #ccc}"
      "figure{display:inline-block;margin:4px;text-align:center;font-size:12px}table{border-collapse:collapse}"
      "td,th{border:1px solid #ccc;padding:2px 6px;font-size:13px}#view{width:640px;height:480px;border:1px solid #999}"
      ".chosen img{border:3px solid #c00}</style>")
    w("<script type='importmap'>{\"imports\":{\"three\":\"./evolve/three/build/three.module.js\","
      "\"three/addons/\":\"./evolve/three/examples/jsm/\"}}</script></head><body>")
    w("<h1>chimera demo</h1><p>Made by <code>make demo</code> from the bundled characters: ingested into "
      "<code>repo/</code>, evolved for three generations (the demo selecting as described in docs/DEMO.md), the "
      "chosen creature animated and made into a printable articulated figure. 3D views need this page served "
      "over HTTP (<code>python3 -m http.server -d out 8000</code>).</p>")

    w("<h2>Evolution</h2>")
    for g in lineage["generations"]:
        n = g["generation"]
        sel = ", ".join(str(i) for i in g.get("selected_before", [])) or "none"
        w(f"<h3>Generation {n}: diversity {g['diversity']:.4f}, {g['suggestions']} suggestions of {g['candidates']} "
          f"tried (selected before it: {esc(sel)}) - <a href='evolve/gen_{n}/gallery.html'>gallery</a></h3>")
        for s in lineage["shapes"]:
            if s["generation"] != n:
                continue
            png = "evolve/" + s["file"][:-4] + ".png"
            cls = " class='chosen'" if creature.endswith(s["file"]) else ""
            parents = ", ".join(str(p) for p in s["parents"])
            w(f"<figure{cls}><a href='evolve/{esc(s['file'])}'><img src='{esc(png)}' alt='{esc(s['name'])}'></a>"
              f"<figcaption>{esc(s['name'])}: {esc(s['tool'])}<br>parents {esc(parents)}</figcaption></figure>")

    w("<h2>The creature</h2>")
    if creature:
        w(f"<p><code>{esc(creature)}</code>, copied to <a href='creature.glb'>creature.glb</a> with its clips")
        if os.path.exists(os.path.join(root, "creature_walk.glb")):
            w(" and a procedural walk in <a href='creature_walk.glb'>creature_walk.glb</a>")
        w(".</p>")
        chain, seen = [], set()
        for s in lineage["shapes"]:
            if creature.endswith(s["file"]):
                todo = [s["id"]]
                while todo:
                    i = todo.pop()
                    if i in seen or i not in shapes:
                        continue
                    seen.add(i)
                    chain.append(shapes[i])
                    todo.extend(shapes[i]["parents"])
        if chain:
            w("<table><tr><th>id</th><th>name</th><th>generation</th><th>tool</th><th>what</th><th>parents</th></tr>")
            for s in sorted(chain, key=lambda s: s["id"]):
                w(f"<tr><td>{s['id']}</td><td>{esc(s['name'])}</td><td>{s['generation']}</td><td>{esc(s['tool'])}</td>"
                  f"<td>{esc(s.get('detail', ''))}</td><td>{esc(', '.join(str(p) for p in s['parents']))}</td></tr>")
            w("</table>")
        w("<div id='view'></div><p id='clips'></p>")
        w("""<script type='module'>
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
const el = document.getElementById('view');
const renderer = new THREE.WebGLRenderer({antialias: true});
renderer.setSize(el.clientWidth, el.clientHeight);
el.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf4f4f4);
scene.add(new THREE.HemisphereLight(0xffffff, 0x666666, 2.5));
const camera = new THREE.PerspectiveCamera(40, el.clientWidth / el.clientHeight, 0.01, 100);
camera.position.set(1.5, 1.2, 2.5);
const controls = new OrbitControls(camera, renderer.domElement);
controls.target.set(0, 0.5, 0);
let mixer = null;
new GLTFLoader().load('creature.glb', (g) => {
  scene.add(g.scene);
  document.getElementById('clips').textContent = 'clips: ' + g.animations.map((a) => a.name).join(', ');
  if (g.animations.length) { mixer = new THREE.AnimationMixer(g.scene); mixer.clipAction(g.animations[0]).play(); }
});
const clock = new THREE.Clock();
renderer.setAnimationLoop(() => { if (mixer) mixer.update(clock.getDelta()); controls.update(); renderer.render(scene, camera); });
</script>""")
    else:
        w("<p>No creature was fabricated (see the demo's output).</p>")

    report_path = os.path.join(root, "print", "report.json")
    w("<h2>The print</h2>")
    if os.path.exists(report_path):
        r = json.load(open(report_path))
        m = r.get("measured", {})
        w(f"<p><a href='print/print.3mf'>print.3mf</a> (all pieces, laid out to print in place), "
          f"<a href='print/report.json'>report.json</a>. Height {r.get('height_mm')} mm; carved volume "
          f"{r.get('carving', {}).get('carved_volume_mm3', 0):.0f} mm&sup3;; measured minimum clearance "
          f"{m.get('min_clearance_mm', 0):.2f} mm and minimum wall {m.get('min_wall_mm', 0):.2f} mm.</p>")
        w("<h3>Pieces</h3><ul>")
        for p in r.get("pieces", []):
            w(f"<li><a href='print/{esc(p['file'])}'>{esc(p['name'])}</a>: {p['triangles']} triangles, "
              f"{p['volume_mm3']:.0f} mm&sup3;</li>")
        w("</ul><h3>Poses</h3><table><tr><th>pose</th><th>file</th><th>margin before carving (mm)</th>"
          "<th>after (mm)</th><th>centre of mass after (mm)</th></tr>")
        for p in r.get("poses", []):
            com = ", ".join(f"{x:.1f}" for x in p["after"]["com_mm"])
            w(f"<tr><td>{esc(p['name'])}</td><td><a href='print/{esc(p['file'])}'>{esc(p['file'])}</a></td>"
              f"<td>{p['before']['margin_mm']:.2f}</td><td>{p['after']['margin_mm']:.2f}</td><td>{com}</td></tr>")
        w("</table><h3>Joints</h3><table><tr><th>joint</th><th>label</th><th>kept</th><th>type</th><th>&rho;</th>"
          "<th>radius (mm)</th><th>reason</th></tr>")
        for j in r.get("joints", []):
            w(f"<tr><td>{esc(j['name'])}</td><td>{esc(j.get('label', ''))}</td><td>{'yes' if j['kept'] else 'no'}</td>"
              f"<td>{esc(j.get('type', ''))}</td><td>{j.get('rho', 0):.3f}</td><td>{j.get('radius_mm', 0):.1f}</td>"
              f"<td>{esc(j.get('reason', ''))}</td></tr>")
        w("</table>")
    else:
        w("<p>No print was made.</p>")
    w("<h2>The studio</h2><p><code>chimera serve --repo out/repo</code>, then open http://127.0.0.1:8080/.</p>")
    w("</body></html>")
    print("\n".join(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
