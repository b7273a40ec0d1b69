// SPDX-License-Identifier: GPL-3.0-or-later
// A repository entry in three.js: load its glb, frame it, play its clips, colour its labelled parts.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const loader = new GLTFLoader();

export function loadEntry(url) {
  return new Promise((resolve, reject) => loader.load(url, resolve, undefined, (e) => reject(new Error(`${url}: ${e.message || e}`))));
}

// Colour per part label: a fixed hue per family so arm.L and arm.R match and colours stay put
// between characters.
const FAMILY_HUE = { torso: 0.08, hips: 0.13, neck: 0.55, head: 0.0, tail: 0.75, arm: 0.33, leg: 0.6,
                     foreleg: 0.28, hindleg: 0.66, wing: 0.85, ear: 0.95, jaw: 0.45 };
export function partColor(label) {
  const family = label.replace(/\.(L|R)$/, '');
  let h = FAMILY_HUE[family];
  if (h === undefined) {
    h = 0;
    for (const c of family) h = (h * 31 + c.charCodeAt(0)) % 997;
    h /= 997;
  }
  const light = label.endsWith('.R') ? 0.42 : 0.55;
  return new THREE.Color().setHSL(h, 0.65, light);
}

export function lights(scene) {
  scene.add(new THREE.HemisphereLight(0xffffff, 0x556070, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 2.0);
  sun.position.set(1.5, 3, 2.5);
  scene.add(sun);
}

// A character on a turntable: root (rotates) holding the glTF scene, a mixer for its clips, a
// skeleton helper and part colouring that can be switched on and off.
export class Character {
  constructor(gltf) {
    this.gltf = gltf;
    this.root = new THREE.Group();
    this.root.add(gltf.scene);
    this.mixer = new THREE.AnimationMixer(gltf.scene);
    this.clips = gltf.animations;
    this.action = null;
    this.meta = (gltf.scene.userData && gltf.scene.userData.chimera) || {};
    this.meshes = [];
    gltf.scene.traverse((o) => { if (o.isMesh) this.meshes.push(o); });
    this.box = new THREE.Box3().setFromObject(gltf.scene);
    this.skeleton = new THREE.SkeletonHelper(gltf.scene);
    this.skeleton.visible = false;
    this.skeleton.material.depthTest = false;
    this.skeleton.material.linewidth = 2;
    this.skeleton.renderOrder = 10;
    this.root.add(this.skeleton);
    this.partsShown = false;
    this.saved = null;
  }

  // Plays clip i (looping); -1 stops and returns to the rest pose.
  play(i) {
    this.mixer.stopAllAction();
    this.action = null;
    if (i >= 0 && i < this.clips.length) {
      this.action = this.mixer.clipAction(this.clips[i]);
      this.action.play();
    }
  }

  update(dt) { this.mixer.update(dt); }

  // Camera looking at the character from the front (+Z is its forward), a little from above
  // and from its left so the thumbnail reads as 3D.
  // zoom < 1 moves closer than the whole bounding sphere (a big view can crop the sphere's empty corners).
  frame(camera, azimuth = 0.45, zoom = 1.05) {
    const size = this.box.getSize(new THREE.Vector3());
    const centre = this.box.getCenter(new THREE.Vector3());
    const radius = Math.max(size.length() / 2, 1e-6);
    const dist = radius / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2)) * zoom;
    camera.position.set(centre.x + dist * Math.sin(azimuth), centre.y + dist * 0.25, centre.z + dist * Math.cos(azimuth));
    camera.near = dist / 100;
    camera.far = dist * 10;
    camera.lookAt(centre);
    camera.updateProjectionMatrix();
    return centre;
  }

  // The labelled parts of the glb's scene extras (chimera.parts: label + face indices counted over
  // the primitives in file order), as one material per part in index order.
  showParts(on) {
    if (on === this.partsShown) return;
    const parts = Array.isArray(this.meta.parts) ? this.meta.parts : [];
    if (on) {
      if (!this.saved) this.saved = this.meshes.map((m) => ({ index: m.geometry.index, groups: m.geometry.groups.slice(), material: m.material }));
      const labelOf = new Map();
      parts.forEach((p, k) => (p.faces || []).forEach((f) => labelOf.set(f, k)));
      const materials = parts.map((p) => new THREE.MeshStandardMaterial({ color: partColor(p.label), roughness: 0.7 }));
      materials.push(new THREE.MeshStandardMaterial({ color: 0x9a9a9a, roughness: 0.8 }));  // no part
      const none = parts.length;
      let offset = 0;
      for (const m of this.meshes) {
        const idx = m.geometry.index;
        const nf = idx ? idx.count / 3 : m.geometry.attributes.position.count / 3;
        const faces = [];
        for (let f = 0; f < nf; ++f) faces.push([labelOf.has(offset + f) ? labelOf.get(offset + f) : none, f]);
        offset += nf;
        faces.sort((a, b) => a[0] - b[0] || a[1] - b[1]);
        const out = new Uint32Array(nf * 3);
        m.geometry.clearGroups();
        let start = 0;
        for (let i = 0; i < nf; ++i) {
          const f = faces[i][1];
          for (let c = 0; c < 3; ++c) out[3 * i + c] = idx ? idx.getX(3 * f + c) : 3 * f + c;
          if (i === nf - 1 || faces[i + 1][0] !== faces[i][0]) {
            m.geometry.addGroup(start * 3, (i + 1 - start) * 3, faces[i][0]);
            start = i + 1;
          }
        }
        m.geometry.setIndex(new THREE.BufferAttribute(out, 1));
        m.material = materials;
      }
    } else if (this.saved) {
      this.meshes.forEach((m, i) => {
        m.geometry.setIndex(this.saved[i].index);
        m.geometry.clearGroups();
        for (const g of this.saved[i].groups) m.geometry.addGroup(g.start, g.count, g.materialIndex);
        m.material = this.saved[i].material;
      });
    }
    this.partsShown = on;
  }

  partLabels() {
    return (Array.isArray(this.meta.parts) ? this.meta.parts : []).map((p) => p.label);
  }
}

// Thumbnails share one WebGL renderer (browsers allow only a few contexts per page): each frame it
// renders every visible thumbnail's scene and copies the pixels into that thumbnail's 2D canvas.
class ThumbnailRenderer {
  constructor(size = 256) {
    this.size = size;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true, alpha: true });
    this.renderer.setPixelRatio(1);
    this.renderer.setSize(size, size, false);
    this.items = new Set();
    this.running = false;
    this.next = 0;        // the thumbnail the next frame starts with
    this.budgetMs = 12;   // of a 16 ms frame, leaving the rest to the page
  }

  add(canvas, character) {
    const scene = new THREE.Scene();
    lights(scene);
    scene.add(character.root);
    const camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);
    const centre = character.frame(camera);
    character.root.position.sub(new THREE.Vector3(centre.x, 0, centre.z));
    character.box.translate(new THREE.Vector3(-centre.x, 0, -centre.z));
    character.frame(camera);
    canvas.width = canvas.height = this.size;
    const item = { canvas, ctx: canvas.getContext('2d'), scene, camera, character, frames: 0 };
    this.items.add(item);
    if (!this.running) { this.running = true; requestAnimationFrame(() => this.tick()); }
    return () => this.items.delete(item);
  }

  // Renders as many thumbnails as fit in a frame's budget, round robin, so that a gallery of a
  // dozen on a software renderer still leaves the page responsive; each one advances by its own
  // elapsed time, so a thumbnail drawn less often still animates at the right speed.
  tick() {
    const start = performance.now();
    const items = [...this.items];
    for (let k = 0; k < items.length; ++k) {
      const it = items[(this.next + k) % items.length];
      if (!it.canvas.isConnected) { this.items.delete(it); continue; }
      const t = performance.now();
      const dt = it.last === undefined ? 0 : Math.min((t - it.last) / 1000, 0.5);
      it.last = t;
      it.character.update(dt);
      it.character.root.rotation.y += dt * 0.4;
      this.renderer.render(it.scene, it.camera);
      it.ctx.clearRect(0, 0, this.size, this.size);
      it.ctx.drawImage(this.renderer.domElement, 0, 0);
      if (++it.frames === 2) it.canvas.dataset.rendered = '1';
      if (performance.now() - start > this.budgetMs) { this.next = (this.next + k + 1) % items.length; break; }
    }
    if (this.items.size === 0) { this.running = false; return; }
    requestAnimationFrame(() => this.tick());
  }
}

let thumbs = null;
export function thumbnails() {
  if (!thumbs) thumbs = new ThumbnailRenderer();
  return thumbs;
}
