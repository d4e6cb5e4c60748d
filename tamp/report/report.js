// SPDX-License-Identifier: BSD-3-Clause
// The report page's script (embedded into report.html by stamp::tamp::reportHtml): builds the
// three.js scene from the precomputed shapes, interpolates the precomputed key poses at the time
// of the one shared slider, draws the time cursor on the Gantt chart, plays back, and, with
// ?selftest=1, checks itself and writes the result into <pre id="selftest">.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const data = JSON.parse(document.getElementById('stamp-data').textContent);
const params = new URLSearchParams(location.search);
const selftest = params.has('selftest');
const endTime = data.endTime;
const frameRate = data.frameRate;

// The world is z-up (as the planner's); three.js defaults to y-up.
THREE.Object3D.DEFAULT_UP.set(0, 0, 1);

const canvas = document.getElementById('scene');
const renderer = new THREE.WebGLRenderer({ canvas, antialias: !selftest, preserveDrawingBuffer: selftest });
renderer.setPixelRatio(selftest ? 1 : Math.min(window.devicePixelRatio || 1, 2));
const scene = new THREE.Scene();
const background = new THREE.Color(0xeef2f6);
scene.background = background;
scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8a80, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(4, -6, 10);
scene.add(sun);
const camera = new THREE.PerspectiveCamera(45, 1, 0.05, 500);
const controls = new OrbitControls(camera, canvas);

// ---- bodies ---------------------------------------------------------------------------------

const robotPalette = [0x4e79a7, 0xe15759, 0x76b7b2, 0xb07aa1, 0x59a14f, 0x9c755f, 0xedc948, 0xff9da7, 0x8cd17d, 0x499894];
const partMaterials = [
  new THREE.MeshLambertMaterial({ color: 0xc9b79c }),  // waiting in the supply
  new THREE.MeshLambertMaterial({ color: 0xff8c1a }),  // carried
  new THREE.MeshLambertMaterial({ color: 0x3a9a4a }),  // placed
];
const staticMaterial = new THREE.MeshLambertMaterial({ color: 0x9a9a9a });
const groundMaterial = new THREE.MeshLambertMaterial({ color: 0xd9d6cf });

function geometryOf(shape) {
  switch (shape.type) {
    case 'box':
      return new THREE.BoxGeometry(shape.size[0], shape.size[1], shape.size[2]);
    case 'cylinder':  // along local z, as in URDF; three.js builds it along y
      return new THREE.CylinderGeometry(shape.radius, shape.radius, shape.length, 28).rotateX(Math.PI / 2);
    case 'sphere':
      return new THREE.SphereGeometry(shape.radius, 24, 16);
    case 'capsule':
      return new THREE.CapsuleGeometry(shape.radius, shape.length, 6, 20).rotateX(Math.PI / 2);
    case 'mesh': {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.Float32BufferAttribute(shape.vertices, 3));
      g.setIndex(shape.triangles);
      g.computeVertexNormals();
      return g;
    }
  }
  return null;
}

function robotMaterial(robot, link) {
  const c = new THREE.Color(robotPalette[robot % robotPalette.length]);
  // Neighbouring links in slightly different shades, so the arm's joints read in the picture.
  c.offsetHSL(0, 0, link % 2 ? 0.12 : 0);
  return new THREE.MeshLambertMaterial({ color: c });
}

const bodies = [];
const linkCounter = {};
for (const b of data.bodies) {
  const group = new THREE.Group();
  group.name = b.name;
  let material = staticMaterial;
  if (b.kind === 'robot') {
    linkCounter[b.index] = (linkCounter[b.index] || 0) + 1;
    material = robotMaterial(b.index, linkCounter[b.index]);
  } else if (b.kind === 'part') {
    material = partMaterials[0];
  } else if (b.kind === 'ground') {
    material = groundMaterial;
  }
  const meshes = [];
  for (const shape of b.shapes) {
    const geometry = geometryOf(shape);
    if (!geometry) continue;
    const mesh = new THREE.Mesh(geometry, material);
    if (shape.pose) {
      mesh.position.set(shape.pose[0], shape.pose[1], shape.pose[2]);
      mesh.quaternion.set(shape.pose[3], shape.pose[4], shape.pose[5], shape.pose[6]);
    }
    group.add(mesh);
    meshes.push(mesh);
  }
  if (b.kind === 'ground') {
    const size = b.shapes[0].size;
    const grid = new THREE.GridHelper(1, Math.max(2, Math.round(Math.max(size[0], size[1]))), 0xb5b1a8, 0xc8c4bb);
    grid.rotation.x = Math.PI / 2;  // GridHelper lies in the x-z plane
    grid.scale.set(Math.max(size[0], size[1]), 1, Math.max(size[0], size[1]));
    grid.position.set(b.shapes[0].pose ? b.shapes[0].pose[0] : 0, b.shapes[0].pose ? b.shapes[0].pose[1] : 0, 0.001);
    group.add(grid);
  }
  const keyTimes = new Float64Array(b.keys.length);
  for (let i = 0; i < b.keys.length; ++i) keyTimes[i] = Math.min(b.keys[i] / frameRate, endTime);
  // Poses come as integer differences to the previous key, in units of data.poseUnit.
  const poses = new Float64Array(b.poses.length);
  const sum = [0, 0, 0, 0, 0, 0, 0];
  for (let i = 0; i < b.poses.length; ++i) {
    sum[i % 7] += b.poses[i];
    poses[i] = sum[i % 7] * data.poseUnit;
  }
  scene.add(group);
  bodies.push({ spec: b, group, meshes, keyTimes, poses, state: -1 });
}

const qa = new THREE.Quaternion();
const qb = new THREE.Quaternion();

/** Index of the last key at or before t (keys are sorted by time). */
function keyIndex(keyTimes, t) {
  let lo = 0;
  let hi = keyTimes.length - 1;
  if (t >= keyTimes[hi]) return hi;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (keyTimes[mid] <= t) lo = mid; else hi = mid;
  }
  return lo;
}

function poseBody(body, t) {
  const k = keyIndex(body.keyTimes, t);
  const p = body.poses;
  const a = 7 * k;
  if (k + 1 >= body.keyTimes.length || body.keyTimes[k + 1] <= body.keyTimes[k]) {
    body.group.position.set(p[a], p[a + 1], p[a + 2]);
    body.group.quaternion.set(p[a + 3], p[a + 4], p[a + 5], p[a + 6]).normalize();
    return;
  }
  const u = Math.min(1, Math.max(0, (t - body.keyTimes[k]) / (body.keyTimes[k + 1] - body.keyTimes[k])));
  const b = a + 7;
  body.group.position.set(p[a] + u * (p[b] - p[a]), p[a + 1] + u * (p[b + 1] - p[a + 1]), p[a + 2] + u * (p[b + 2] - p[a + 2]));
  qa.set(p[a + 3], p[a + 4], p[a + 5], p[a + 6]).normalize();
  qb.set(p[b + 3], p[b + 4], p[b + 5], p[b + 6]).normalize();
  body.group.quaternion.slerpQuaternions(qa, qb, u);
}

function partState(spec, t) {
  let state = 0;
  for (const [start, s] of spec.states) if (start <= t) state = s;
  return state;
}

// ---- time, slider, chart cursor ---------------------------------------------------------------

const slider = document.getElementById('time');
const clock = document.getElementById('clock');
const playButton = document.getElementById('play');
const speedSelect = document.getElementById('speed');
const svg = document.querySelector('#gantt svg');
const svgNS = 'http://www.w3.org/2000/svg';
let cursor = null;
if (svg) {
  cursor = document.createElementNS(svgNS, 'line');
  cursor.setAttribute('id', 'cursor');
  cursor.setAttribute('y1', String(Number(svg.dataset.top) - 4));
  cursor.setAttribute('y2', String(Number(svg.dataset.bottom) + 4));
  cursor.setAttribute('stroke', '#c0392b');
  cursor.setAttribute('stroke-width', '1.5');
  cursor.setAttribute('pointer-events', 'none');
  svg.appendChild(cursor);
  // Clicking the chart jumps to that time.
  svg.addEventListener('click', (event) => {
    const m = svg.getScreenCTM();
    if (!m) return;
    const point = new DOMPoint(event.clientX, event.clientY).matrixTransform(m.inverse());
    setTime((point.x - Number(svg.dataset.x0)) / Number(svg.dataset.scale), true);
  });
}

let time = 0;
let framesDrawn = 0;

function render() {
  renderer.render(scene, camera);
  ++framesDrawn;
  document.body.dataset.framesDrawn = String(framesDrawn);
}

function setTime(t, updateSlider) {
  time = Math.min(endTime, Math.max(0, Number.isFinite(t) ? t : 0));
  for (const body of bodies) {
    poseBody(body, time);
    if (body.spec.kind === 'part') {
      const state = partState(body.spec, time);
      if (state !== body.state) {
        body.state = state;
        for (const mesh of body.meshes) mesh.material = partMaterials[state];
      }
    }
  }
  if (updateSlider) slider.value = String(time);
  clock.textContent = time.toFixed(2) + ' / ' + endTime.toFixed(2) + ' s';
  if (cursor) {
    const x = Number(svg.dataset.x0) + Number(svg.dataset.scale) * time;
    cursor.setAttribute('x1', String(x));
    cursor.setAttribute('x2', String(x));
  }
  render();
}

slider.addEventListener('input', () => setTime(Number(slider.value), false));

let playing = false;
let lastTick = 0;
function tick(now) {
  if (!playing) return;
  const dt = lastTick ? (now - lastTick) / 1000 : 0;
  lastTick = now;
  const next = time + dt * Number(speedSelect.value);
  setTime(next, true);
  if (next >= endTime) {
    setPlaying(false);
    return;
  }
  requestAnimationFrame(tick);
}
function setPlaying(on) {
  playing = on;
  playButton.textContent = on ? 'Pause' : 'Play';
  if (on) {
    if (time >= endTime) setTime(0, true);
    lastTick = 0;
    requestAnimationFrame(tick);
  }
}
playButton.addEventListener('click', () => setPlaying(!playing));
window.addEventListener('keydown', (event) => {
  if (event.code === 'Space' && event.target === document.body) {
    event.preventDefault();
    setPlaying(!playing);
  }
});

// ---- camera and size --------------------------------------------------------------------------

function resize() {
  const w = Math.max(1, canvas.clientWidth);
  const h = Math.max(1, canvas.clientHeight);
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
}

function frameScene() {
  // Everything but the ground, at the start and at the end (supply and finished building).
  const box = new THREE.Box3();
  for (const t of [0, endTime]) {
    setTime(t, false);
    for (const body of bodies) if (body.spec.kind !== 'ground') box.expandByObject(body.group);
  }
  if (box.isEmpty()) box.set(new THREE.Vector3(-1, -1, 0), new THREE.Vector3(1, 1, 1));
  const centre = box.getCenter(new THREE.Vector3());
  const radius = Math.max(0.5, box.getSize(new THREE.Vector3()).length() / 2);
  controls.target.copy(centre);
  // Far enough for the bounding sphere to fit the 45 degree vertical field of view.
  camera.position.copy(centre).add(new THREE.Vector3(0.9, -1.5, 0.9).normalize().multiplyScalar(radius * 2.7));
  camera.near = radius / 100;
  camera.far = radius * 50;
  camera.updateProjectionMatrix();
  controls.update();
}

resize();
frameScene();
controls.addEventListener('change', render);
new ResizeObserver(() => { resize(); render(); }).observe(canvas);
// ?t=SECONDS opens the page at that moment of the plan.
setTime(params.has('t') ? Number(params.get('t')) : 0, true);
document.getElementById('status').textContent =
  data.robots.length + ' robots, ' + bodies.filter((b) => b.spec.kind === 'part').length + ' parts, ' +
  endTime.toFixed(2) + ' s, ' + data.frames + ' frames';

// ---- test hooks and self-test ------------------------------------------------------------------

function pixelStats() {
  const gl = renderer.getContext();
  const w = gl.drawingBufferWidth;
  const h = gl.drawingBufferHeight;
  const pixels = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
  const hex = background.getHex();  // sRGB, as the canvas shows it
  const bg = [(hex >> 16) & 255, (hex >> 8) & 255, hex & 255];
  let drawn = 0;
  let hash = 2166136261;
  for (let i = 0; i < pixels.length; i += 4) {
    if (Math.abs(pixels[i] - bg[0]) + Math.abs(pixels[i + 1] - bg[1]) + Math.abs(pixels[i + 2] - bg[2]) > 24) ++drawn;
    hash = Math.imul(hash ^ pixels[i] ^ (pixels[i + 1] << 8) ^ (pixels[i + 2] << 16), 16777619) >>> 0;
  }
  return { width: w, height: h, drawn, fraction: drawn / (w * h), checksum: hash };
}

function worldPositions(kind) {
  const out = {};
  const v = new THREE.Vector3();
  for (const body of bodies) {
    if (body.spec.kind !== kind) continue;
    body.group.updateWorldMatrix(true, false);
    body.group.getWorldPosition(v);
    out[body.spec.name] = [v.x, v.y, v.z];
  }
  return out;
}

function stateCounts() {
  const counts = [0, 0, 0];
  for (const body of bodies) if (body.spec.kind === 'part') ++counts[body.state];
  return { waiting: counts[0], carried: counts[1], placed: counts[2] };
}

window.stampReport = { setTime: (t) => setTime(t, true), time: () => time, worldPositions, pixelStats, stateCounts,
                       framesDrawn: () => framesDrawn, data };

function runSelftest() {
  // Everything goes through the slider as a user would move it.
  const seek = (t) => {
    slider.value = String(t);
    slider.dispatchEvent(new Event('input', { bubbles: true }));
  };
  const cursorX = () => (cursor ? Number(cursor.getAttribute('x1')) : NaN);
  seek(0);
  const start = { time, pixels: pixelStats(), robots: worldPositions('robot'), cursor: cursorX(), parts: stateCounts() };
  seek(endTime / 2);
  const middle = { time, pixels: pixelStats(), robots: worldPositions('robot'), cursor: cursorX(), parts: stateCounts() };
  seek(endTime);
  const end = { time, pixels: pixelStats(), cursor: cursorX(), parts: stateCounts() };
  let moved = 0;
  let movedLink = '';
  for (const name of Object.keys(start.robots)) {
    const a = start.robots[name];
    const b = middle.robots[name];
    const d = Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
    if (d > moved) { moved = d; movedLink = name; }
  }
  const checks = {
    framesDrawn: framesDrawn >= 3,
    sceneDrawn: start.pixels.fraction > 0.02 && middle.pixels.fraction > 0.02,
    sliderMovesRobots: moved > 0.01,
    pictureChanges: start.pixels.checksum !== middle.pixels.checksum,
    cursorMoves: end.cursor > middle.cursor && middle.cursor > start.cursor,
    sliderReachesEnd: Math.abs(end.time - endTime) < 1e-9,
  };
  // The caller may say how many parts the plan has: all wait at 0 and are placed at the end.
  if (params.has('expectParts')) {
    const n = Number(params.get('expectParts'));
    checks.partsWaitThenArePlaced = start.parts.waiting === n && end.parts.placed === n;
  }
  const pass = Object.values(checks).every(Boolean);
  const result = {
    pass, checks, framesDrawn, robotMoved: moved, movedLink,
    linkBefore: start.robots[movedLink], linkAfter: middle.robots[movedLink],
    pixels: { start: start.pixels, middle: middle.pixels, end: end.pixels },
    cursor: [start.cursor, middle.cursor, end.cursor],
    parts: { start: start.parts, middle: middle.parts, end: end.parts },
    frames: data.frames, bodies: bodies.length, endTime,
    renderer: (() => {
      const gl = renderer.getContext();
      const info = gl.getExtension('WEBGL_debug_renderer_info');
      return info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
    })(),
  };
  const pre = document.getElementById('selftest');
  pre.hidden = false;
  pre.dataset.result = pass ? 'pass' : 'fail';
  pre.textContent = JSON.stringify(result, null, 1);
  document.title = 'selftest ' + (pass ? 'pass' : 'fail');
}

if (selftest) runSelftest();
