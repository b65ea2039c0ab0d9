// The replay page's viewer: the Panda drawn from Franka's collision capsules
// (the simulator's contact model), the spheres covering them coloured by their
// clearance, the cubby walls, targets, way points and the end-effector path,
// played back over the run's samples; the speed, clearance and limit-ratio
// plots follow the time cursor. The data is the page's #replay-data element:
// {title, runs: [one *.replay.json document per run]} (docs/replay.md).
// Everything is in the robot's base frame, z up, metres.
import * as THREE from 'three';

const page = JSON.parse(document.getElementById('replay-data').textContent);
const runs = page.runs;
const params = new URLSearchParams(location.search);

const colours = {
  arm: 0x2f6fdc, wall: 0xc9ad7f, wallEdge: 0x8a6d3b, table: 0xdfe3e8, target: 0xe8590c, targetDone: 0xf0a070,
  waypoint: 0x9c36b5, path: 0x495057, pathAhead: 0xadb5bd, background: 0xf4f6f8,
};
const runPalette = ['#1971c2', '#e8590c', '#2f9e44', '#9c36b5', '#c2255c', '#0c8599', '#5f3dc4', '#e67700'];
// Covering-sphere colour by clearance (m): red at or below 0, yellow at 2.5 cm, green from 5 cm.
const clearanceNear = 0.025, clearanceFar = 0.05;
const red = new THREE.Color(0xe03131), yellow = new THREE.Color(0xf2c12e), green = new THREE.Color(0x2fb344);
function clearanceColour(c, out) {
  if (!(c > 0)) return out.copy(red);
  if (c < clearanceNear) return out.copy(red).lerp(yellow, c / clearanceNear);
  if (c < clearanceFar) return out.copy(yellow).lerp(green, (c - clearanceNear) / (clearanceFar - clearanceNear));
  return out.copy(green);
}

// The nearer a wall, the more a sphere stands out.
function sphereOpacity(c) {
  return c >= clearanceFar ? 0.35 : c <= 0 ? 0.7 : 0.7 - 0.35 * (c / clearanceFar);
}

function showError(text) {
  const box = document.getElementById('error');
  box.hidden = false;
  box.textContent = text;
}
window.addEventListener('error', (e) => showError(String(e.message || e)));

// ---- renderer, camera, light ----
THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
const box = document.getElementById('canvas-box');
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
box.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(colours.background);
const camera = new THREE.PerspectiveCamera(40, 1, 0.02, 50);
scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(-1.5, -2.0, 3.0);
scene.add(sun);

// A simple orbit around a target point: drag turns, shift-drag or right-drag
// pans, the wheel zooms.
const view = { target: new THREE.Vector3(), distance: 1, azimuth: 0, elevation: 0 };
function resetView() {
  view.target.set(0.3, 0.0, 0.42);
  view.distance = 2.9;
  view.azimuth = THREE.MathUtils.degToRad(215);
  view.elevation = THREE.MathUtils.degToRad(32);
  placeCamera();
}
function placeCamera() {
  const ce = Math.cos(view.elevation);
  camera.position.set(
    view.target.x + view.distance * ce * Math.cos(view.azimuth),
    view.target.y + view.distance * ce * Math.sin(view.azimuth),
    view.target.z + view.distance * Math.sin(view.elevation));
  camera.lookAt(view.target);
  requestRender();
}
{
  let drag = null;
  const el = renderer.domElement;
  el.addEventListener('contextmenu', (e) => e.preventDefault());
  el.addEventListener('pointerdown', (e) => {
    drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey };
    el.setPointerCapture(e.pointerId);
  });
  el.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX;
    drag.y = e.clientY;
    if (drag.pan) {
      const scale = view.distance / el.clientHeight;
      const right = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 0);
      const up = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 1);
      view.target.addScaledVector(right, -dx * scale).addScaledVector(up, dy * scale);
    } else {
      view.azimuth -= dx * 0.008;
      view.elevation = THREE.MathUtils.clamp(view.elevation + dy * 0.008, -1.45, 1.45);
    }
    placeCamera();
  });
  el.addEventListener('pointerup', () => { drag = null; });
  el.addEventListener('wheel', (e) => {
    e.preventDefault();
    view.distance = THREE.MathUtils.clamp(view.distance * Math.exp(e.deltaY * 0.001), 0.3, 15);
    placeCamera();
  }, { passive: false });
}

// ---- the arm: one group per frame of the run's "frames", posed per sample ----
const model = runs[0];
const frameGroups = model.frames.map(() => new THREE.Group());
const arm = new THREE.Group();
frameGroups.forEach((g) => arm.add(g));
scene.add(arm);
const capsuleMaterial = new THREE.MeshLambertMaterial({ color: colours.arm });
const capsuleMeshes = [];
const axisY = new THREE.Vector3(0, 1, 0);
for (const c of model.capsules) {
  const a = new THREE.Vector3(...c.a), b = new THREE.Vector3(...c.b);
  const length = a.distanceTo(b);
  const mesh = new THREE.Mesh(new THREE.CapsuleGeometry(c.radius, length, 6, 20), capsuleMaterial);
  mesh.position.copy(a).add(b).multiplyScalar(0.5);
  if (length > 0) mesh.quaternion.setFromUnitVectors(axisY, b.clone().sub(a).normalize());
  frameGroups[c.frame].add(mesh);
  capsuleMeshes.push(mesh);
}
const sphereMeshes = [];
const sphereGeometry = new THREE.SphereGeometry(1, 16, 12);
for (const s of model.spheres) {
  const material = new THREE.MeshBasicMaterial({ color: green, transparent: true, opacity: 0.4, depthWrite: false });
  const mesh = new THREE.Mesh(sphereGeometry, material);
  mesh.position.set(...s.center);
  mesh.scale.setScalar(s.radius);
  mesh.renderOrder = 2;
  frameGroups[s.frame].add(mesh);
  sphereMeshes.push(mesh);
}

// ---- per run: walls, targets, way points, path ----
const wallGroup = new THREE.Group();
scene.add(wallGroup);
const wallMaterial = new THREE.MeshLambertMaterial({ color: colours.wall, transparent: true, opacity: 0.28, depthWrite: false });
const tableMaterial = new THREE.MeshLambertMaterial({ color: colours.table });
const edgeMaterial = new THREE.LineBasicMaterial({ color: colours.wallEdge, transparent: true, opacity: 0.55 });

function buildWalls(run) {
  wallGroup.clear();
  for (const w of run.walls) {
    const size = w.half_extents.map((h) => 2 * h);
    if (w.kind === 'table') {
      // Only its top is worth drawing: a slab the size of the workspace.
      const top = new THREE.Mesh(new THREE.PlaneGeometry(3, 3), tableMaterial);
      top.position.set(w.center[0] + 0.25, w.center[1], w.center[2] + w.half_extents[2] - 0.0005);
      wallGroup.add(top);
      const grid = new THREE.GridHelper(3, 30, 0xc3c9d1, 0xd3d8de);
      grid.rotation.x = Math.PI / 2;
      grid.position.copy(top.position).add(new THREE.Vector3(0, 0, 0.0005));
      wallGroup.add(grid);
      continue;
    }
    const geometry = new THREE.BoxGeometry(...size);
    const mesh = new THREE.Mesh(geometry, wallMaterial);
    mesh.position.set(...w.center);
    mesh.rotation.z = w.yaw;
    mesh.renderOrder = 1;
    wallGroup.add(mesh);
    const edges = new THREE.LineSegments(new THREE.EdgesGeometry(geometry), edgeMaterial);
    edges.position.copy(mesh.position);
    edges.rotation.copy(mesh.rotation);
    wallGroup.add(edges);
  }
}

const markerGroup = new THREE.Group();
scene.add(markerGroup);
let targetMeshes = [];
const targetGeometry = new THREE.SphereGeometry(0.018, 16, 12);
const waypointGeometry = new THREE.OctahedronGeometry(0.016);
function buildMarkers(run) {
  markerGroup.clear();
  targetMeshes = [];
  run.targets.forEach((t) => {
    const m = new THREE.Mesh(targetGeometry, new THREE.MeshLambertMaterial({ color: colours.target }));
    m.position.set(...t.point);
    markerGroup.add(m);
    targetMeshes.push(m);
    if (t.waypoint) {
      const w = new THREE.Mesh(waypointGeometry, new THREE.MeshLambertMaterial({ color: colours.waypoint }));
      w.position.set(...t.waypoint);
      markerGroup.add(w);
      const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints([w.position, m.position]),
        new THREE.LineDashedMaterial({ color: colours.waypoint, dashSize: 0.02, gapSize: 0.015 }));
      line.computeLineDistances();
      markerGroup.add(line);
    }
  });
}

function pathGeometry(run) {
  const ee = run.samples.ee;
  const positions = new Float32Array(ee.length * 3);
  ee.forEach((p, i) => positions.set(p, 3 * i));
  return new THREE.BufferGeometry().setAttribute('position', new THREE.BufferAttribute(positions, 3));
}
const pathGroup = new THREE.Group();
scene.add(pathGroup);
let pathDone = null;
function buildPath(run) {
  pathGroup.clear();
  const geometry = pathGeometry(run);
  pathGroup.add(new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: colours.pathAhead })));
  pathDone = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: colours.path, linewidth: 2 }));
  pathDone.renderOrder = 3;
  pathGroup.add(pathDone);
}
const otherPaths = new THREE.Group();
scene.add(otherPaths);
runs.forEach((run, i) => {
  const line = new THREE.Line(pathGeometry(run), new THREE.LineBasicMaterial({ color: runPalette[i % runPalette.length] }));
  line.userData.run = i;
  otherPaths.add(line);
});
otherPaths.visible = false;

// ---- plots ----
class Plot {
  constructor(canvas, options) {
    this.canvas = canvas;
    this.options = options;
    this.base = document.createElement('canvas');
    canvas.addEventListener('pointerdown', (e) => this.seek(e));
    canvas.addEventListener('pointermove', (e) => { if (e.buttons) this.seek(e); });
  }
  seek(e) {
    const r = this.canvas.getBoundingClientRect();
    const f = (e.clientX - r.left - this.left) / (r.width - this.left - this.right);
    setTime(THREE.MathUtils.clamp(f, 0, 1) * duration(), true);
  }
  // Redraws the curves (once per run and size); draw() adds the cursor.
  build(run) {
    const dpr = window.devicePixelRatio || 1;
    const w = this.canvas.clientWidth, h = this.canvas.clientHeight;
    for (const c of [this.canvas, this.base]) { c.width = Math.round(w * dpr); c.height = Math.round(h * dpr); }
    const g = this.base.getContext('2d');
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, w, h);
    this.left = 40; this.right = 6; this.top = 6; this.bottom = 16;
    const t = run.samples.t, t0 = 0, t1 = Math.max(duration(), 1e-3);
    const series = this.options.series(run);
    let lo = this.options.min, hi = this.options.max;
    for (const s of series) for (const v of s.values) {
      if (v === null) continue;
      if (this.options.fitMin) lo = Math.min(lo, v);
      if (this.options.fitMax) hi = Math.max(hi, v);
    }
    if (this.options.cap !== undefined) hi = Math.min(hi, this.options.cap);
    if (this.options.floor !== undefined) lo = Math.max(lo, this.options.floor);
    if (hi <= lo) hi = lo + 1;
    this.lo = lo; this.hi = hi; this.t1 = t1;
    const x = (tt) => this.left + (tt - t0) / (t1 - t0) * (w - this.left - this.right);
    const y = (v) => this.top + (1 - (Math.min(Math.max(v, lo), hi) - lo) / (hi - lo)) * (h - this.top - this.bottom);
    this.x = x; this.y = y;
    g.strokeStyle = '#d5dae0'; g.lineWidth = 1; g.fillStyle = '#4a5563'; g.font = '10px system-ui, sans-serif';
    g.strokeRect(this.left, this.top, w - this.left - this.right, h - this.top - this.bottom);
    for (const v of [lo, (lo + hi) / 2, hi]) g.fillText(formatTick(v), 2, y(v) + 3);
    g.fillText('0', this.left - 3, h - 4);
    g.fillText(`${t1.toFixed(1)} s`, w - this.right - 30, h - 4);
    for (const ref of this.options.references || []) {
      if (ref < lo || ref > hi) continue;
      g.strokeStyle = '#868e96'; g.setLineDash([4, 3]);
      g.beginPath(); g.moveTo(this.left, y(ref)); g.lineTo(w - this.right, y(ref)); g.stroke();
      g.setLineDash([]);
    }
    for (const e of run.events) {
      g.strokeStyle = '#ced4da';
      g.beginPath(); g.moveTo(x(e.t), this.top); g.lineTo(x(e.t), h - this.bottom); g.stroke();
    }
    for (const s of series) {
      g.strokeStyle = s.colour; g.lineWidth = 1.3;
      g.beginPath();
      let pen = false;
      s.values.forEach((v, i) => {
        if (v === null) { pen = false; return; }
        if (pen) g.lineTo(x(t[i]), y(v)); else g.moveTo(x(t[i]), y(v));
        pen = true;
      });
      g.stroke();
    }
  }
  draw(time) {
    const g = this.canvas.getContext('2d');
    g.setTransform(1, 0, 0, 1, 0, 0);
    g.clearRect(0, 0, this.canvas.width, this.canvas.height);
    g.drawImage(this.base, 0, 0);
    const dpr = window.devicePixelRatio || 1;
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.strokeStyle = '#e03131'; g.lineWidth = 1.5;
    const cx = this.x(time);
    g.beginPath(); g.moveTo(cx, this.top); g.lineTo(cx, this.canvas.clientHeight - this.bottom); g.stroke();
  }
}
function formatTick(v) {
  const a = Math.abs(v);
  return a >= 10 ? v.toFixed(0) : a >= 1 ? v.toFixed(1) : v.toFixed(2);
}
const plots = [
  new Plot(document.getElementById('plot-speed'), {
    min: 0, max: 0.1, fitMax: true,
    series: (run) => [{ values: run.samples.speed, colour: '#1d2430' }],
  }),
  new Plot(document.getElementById('plot-clearance'), {
    min: 0, max: 0.05, fitMin: true, fitMax: true, cap: 0.2, references: [0],
    series: (run) => [{ values: run.samples.min_clearance, colour: '#2f9e44' }],
  }),
  new Plot(document.getElementById('plot-ratios'), {
    min: 0, max: 1.1, fitMax: true, cap: 5, references: [1],
    series: (run) => [
      { values: run.samples.velocity_ratio, colour: '#1971c2' },
      { values: run.samples.acceleration_ratio, colour: '#e8590c' },
      { values: run.samples.jerk_ratio, colour: '#9c36b5' },
    ],
  }),
];

// ---- state: which run, what time ----
let current = 0;
let time = 0;
let playing = false;
let renderPending = true;
function run() { return runs[current]; }
function duration() {
  const t = run().samples.t;
  return t.length ? t[t.length - 1] : 0;
}
// The sample at or before `tt`, and how far toward the next one.
function locate(tt) {
  const t = run().samples.t;
  let lo = 0, hi = t.length - 1;
  if (hi <= 0 || tt <= t[0]) return { i: 0, f: 0 };
  if (tt >= t[hi]) return { i: hi, f: 0 };
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (t[mid] <= tt) lo = mid; else hi = mid;
  }
  return { i: lo, f: (tt - t[lo]) / (t[lo + 1] - t[lo]) };
}

const slider = document.getElementById('time');
const clock = document.getElementById('clock');
const readout = document.getElementById('readout');
const qa = new THREE.Quaternion(), qb = new THREE.Quaternion(), colour = new THREE.Color();
function applyTime() {
  const r = run(), s = r.samples;
  if (!s.count) return;
  const { i, f } = locate(time);
  const j = Math.min(i + 1, s.count - 1);
  const pa = s.pose[i], pb = s.pose[j];
  frameGroups.forEach((g, k) => {
    const o = 7 * k;
    g.position.set(pa[o] + f * (pb[o] - pa[o]), pa[o + 1] + f * (pb[o + 1] - pa[o + 1]), pa[o + 2] + f * (pb[o + 2] - pa[o + 2]));
    qa.set(pa[o + 3], pa[o + 4], pa[o + 5], pa[o + 6]);
    qb.set(pb[o + 3], pb[o + 4], pb[o + 5], pb[o + 6]);
    g.quaternion.slerpQuaternions(qa, qb, f);
  });
  const nearest = f < 0.5 ? i : j;
  const clearance = s.clearance[nearest];
  sphereMeshes.forEach((m, k) => {
    clearanceColour(clearance[k], m.material.color);
    m.material.opacity = sphereOpacity(clearance[k]);
  });
  if (pathDone) pathDone.geometry.setDrawRange(0, nearest + 1);
  const goal = s.goal[nearest];
  targetMeshes.forEach((m, k) => {
    m.scale.setScalar(k === goal ? 1.6 : 1);
    m.material.color.set(k < goal || goal < 0 ? colours.targetDone : colours.target);
  });
  slider.value = String(time);
  clock.textContent = `${time.toFixed(3)} s`;
  let closest = 0;
  clearance.forEach((c, k) => { if (c < clearance[closest]) closest = k; });
  const goalName = goal >= 0 && r.targets[goal] ? r.targets[goal].name : '-';
  const fixed = (v, d) => (v === null || v === undefined ? '-' : v.toFixed(d));
  readout.textContent =
    `t ${s.t[nearest].toFixed(3)} s   goal ${goalName}\n` +
    `speed ${fixed(s.speed[nearest], 3)} m/s   clearance ${fixed(s.min_clearance[nearest], 4)} m\n` +
    `nearest wall: sphere ${closest} on ${model.frames[model.spheres[closest].frame]}\n` +
    `commanded/limit: velocity ${fixed(s.velocity_ratio[nearest], 2)}, ` +
    `acceleration ${fixed(s.acceleration_ratio[nearest], 2)}, jerk ${fixed(s.jerk_ratio[nearest], 2)}`;
  requestRender();
}
function setTime(tt, pause) {
  time = THREE.MathUtils.clamp(Number(tt) || 0, 0, duration());
  if (pause) setPlaying(false);
  applyTime();
}

const runsBox = document.getElementById('runs');
runs.forEach((r, i) => {
  const label = document.createElement('label');
  const input = document.createElement('input');
  input.type = 'radio';
  input.name = 'run';
  input.value = String(i);
  input.addEventListener('change', () => setRun(i));
  label.append(input, r.run.label || `run ${i + 1}`);
  label.title = r.run.program || '';
  if (runs.length > 1) label.style.borderLeft = `4px solid ${runPalette[i % runPalette.length]}`;
  runsBox.appendChild(label);
});
if (runs.length < 2) runsBox.hidden = true;

function setRun(i) {
  current = THREE.MathUtils.clamp(Math.round(Number(i) || 0), 0, runs.length - 1);
  [...runsBox.children].forEach((label, k) => {
    label.classList.toggle('active', k === current);
    label.querySelector('input').checked = k === current;
  });
  const r = run();
  buildWalls(r);
  buildMarkers(r);
  buildPath(r);
  slider.max = String(duration());
  slider.step = String(r.sample_period_s / 4);
  const facts = document.getElementById('facts');
  facts.replaceChildren();
  const rows = [['program', r.run.program], ...(r.run.csv ? [['trajectory', r.run.csv]] : []), ...r.run.facts];
  for (const [k, v] of rows) {
    const dt = document.createElement('dt'); dt.textContent = k;
    const dd = document.createElement('dd'); dd.textContent = v;
    facts.append(dt, dd);
  }
  const events = document.getElementById('events');
  events.replaceChildren();
  for (const e of r.events) {
    const li = document.createElement('li');
    li.textContent = `${e.t.toFixed(3)} s  ${e.text}`;
    li.addEventListener('click', () => setTime(e.t, true));
    events.appendChild(li);
  }
  otherPaths.children.forEach((line) => { line.visible = line.userData.run !== current; });
  plots.forEach((p) => p.build(r));
  setTime(time);
}

// ---- controls ----
const playButton = document.getElementById('play');
const rate = document.getElementById('rate');
function setPlaying(on) {
  playing = on;
  playButton.textContent = on ? 'pause' : 'play';
  if (on && time >= duration()) time = 0;
  lastFrame = null;
}
playButton.addEventListener('click', () => setPlaying(!playing));
slider.addEventListener('input', () => setTime(parseFloat(slider.value), true));
function bindToggle(id, apply) {
  const input = document.getElementById(id);
  const key = id.replace('show-', '');
  if (params.has(key)) input.checked = params.get(key) !== '0';
  const update = () => { apply(input.checked); requestRender(); };
  input.addEventListener('change', update);
  update();
}
bindToggle('show-spheres', (on) => sphereMeshes.forEach((m) => { m.visible = on; }));
bindToggle('show-capsules', (on) => capsuleMeshes.forEach((m) => { m.visible = on; }));
bindToggle('show-walls', (on) => { wallGroup.visible = on; });
bindToggle('show-all-paths', (on) => { otherPaths.visible = on; });
document.getElementById('reset-view').addEventListener('click', resetView);
window.addEventListener('keydown', (e) => {
  if (e.target instanceof HTMLInputElement && e.target.type !== 'range' && e.target.type !== 'checkbox') return;
  const step = run().sample_period_s;
  if (e.code === 'Space') { e.preventDefault(); setPlaying(!playing); }
  else if (e.code === 'ArrowRight') { e.preventDefault(); setTime(time + step, true); }
  else if (e.code === 'ArrowLeft') { e.preventDefault(); setTime(time - step, true); }
});

// ---- drawing ----
function requestRender() { renderPending = true; }
function resize() {
  const w = box.clientWidth, h = box.clientHeight;
  if (w === 0 || h === 0) return;
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  plots.forEach((p) => p.build(run()));
  requestRender();
}
function renderNow() {
  renderer.render(scene, camera);
  plots.forEach((p) => p.draw(time));
  renderPending = false;
}
let lastFrame = null;
function frame(now) {
  if (playing) {
    if (lastFrame !== null) {
      time += (now - lastFrame) / 1000 * parseFloat(rate.value);
      if (time >= duration()) { time = duration(); setPlaying(false); }
      applyTime();
    }
    lastFrame = now;
  }
  if (renderPending) renderNow();
  requestAnimationFrame(frame);
}
new ResizeObserver(resize).observe(box);

// ---- start: ?run=I&t=SECONDS&play=1&spheres=0&capsules=0&walls=0&all-paths=1 ----
resetView();
resize();
setRun(params.get('run') || 0);
setTime(params.get('t') || 0);
if (params.get('play') === '1') setPlaying(true);
renderNow();
requestAnimationFrame(frame);

// For tests and for scripting the page from a browser's console.
window.loomReplay = {
  ready: true,
  three: THREE.REVISION,
  runCount: runs.length,
  runLabels: runs.map((r) => r.run.label),
  setRun: (i) => { setRun(i); renderNow(); },
  setTime: (t) => { setTime(t, true); renderNow(); },
  run: () => current,
  time: () => time,
  duration,
  sampleIndex: () => locate(time).i,
  // Where a point (robot frame, m) appears on the page, in CSS pixels from the viewport's top left.
  project: (p) => {
    const v = new THREE.Vector3(...p).project(camera);
    const r = renderer.domElement.getBoundingClientRect();
    return { x: r.left + (v.x + 1) / 2 * r.width, y: r.top + (1 - v.y) / 2 * r.height, inFront: v.z < 1 };
  },
  canvasRect: () => {
    const r = renderer.domElement.getBoundingClientRect();
    return { x: r.left, y: r.top, width: r.width, height: r.height };
  },
};
document.body.dataset.ready = '1';
