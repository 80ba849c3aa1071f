// SPDX-License-Identifier: MIT
// perimeter view: a 3D replay of a run folder. Data from the server:
// /api/scene.json (robots, team, Gamma, surfaces, frame times),
// /api/frames.bin (positions and modulation per kept frame), /run/metrics.csv.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { decodeFrames, interpolate, classify, sensingLinks, parseMetrics, frameAt, FREE, YIELDING, EMERGENCY } from './state.js';
import { makeCharts } from './charts.js';

const $ = (id) => document.getElementById(id);
const STATE_COLOURS = { [FREE]: new THREE.Color('#2a9d3f'), [YIELDING]: new THREE.Color('#f0a202'), [EMERGENCY]: new THREE.Color('#d62828') };
const BACKGROUND = 0xf4f5f7;
const LINKS_AUTO_MAX = 60;       // links on by default up to this many robots
const LINKS_LIMIT = 200000;      // never draw more links than this
const TRAIL_BUDGET = 400000;     // trail vertices over all robots

async function fetchOk(url, kind) {
  const r = await fetch(url);
  if (!r.ok) throw new Error(`${url}: HTTP ${r.status}`);
  return kind === 'json' ? r.json() : kind === 'bin' ? r.arrayBuffer() : r.text();
}

async function main() {
  const [scene, bin, metricsText] = await Promise.all([
    fetchOk('/api/scene.json', 'json'), fetchOk('/api/frames.bin', 'bin'), fetchOk('/run/metrics.csv', 'text')]);
  const N = scene.frames.robots, F = scene.frames.count, times = scene.frames.times;
  const { positions, modulation } = decodeFrames(bin, F, N);
  const metrics = parseMetrics(metricsText);
  const radius = Float32Array.from(scene.robots.radius), sensing = Float32Array.from(scene.robots.sensing_radius);
  const ra = scene.team.augmented_radius, d1 = 2 * ra + scene.team.epsilon;
  const maxR = sensing.reduce((a, b) => Math.max(a, b), 0);
  const t0 = times[0], t1 = times[F - 1];
  const s = scene.summary;
  $('title').textContent = `perimeter view — ${scene.name}`;
  $('summary').textContent = `${N} robots, t = ${t0}…${t1.toFixed(2)} s, ${F} of ${scene.frames.logged} logged steps` +
    (s ? `; converged: ${s.converged ? 'yes' : 'no'}, final W = ${Number(s.final_W).toPrecision(3)}, collisions: ${s.collisions}` : '');

  // Renderer, z up (docs/conventions.md).
  const canvas = $('scene');
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: N <= 2000, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
  const world = new THREE.Scene();
  world.background = new THREE.Color(BACKGROUND);
  const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 1e5);
  camera.up.set(0, 0, 1);
  world.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(3, -5, 8);
  world.add(sun);

  // Frame the run and Gamma.
  const bmin = new THREE.Vector3(...scene.bounds.min), bmax = new THREE.Vector3(...scene.bounds.max);
  for (const loop of scene.curve.gamma)
    for (let k = 0; k < loop.points.length; k += 3) {
      const p = new THREE.Vector3(loop.points[k], loop.points[k + 1], loop.points[k + 2]);
      bmin.min(p); bmax.max(p);
    }
  const centre = bmin.clone().add(bmax).multiplyScalar(0.5);
  const size = Math.max(bmax.clone().sub(bmin).length(), 4 * ra, 1);
  camera.position.copy(centre).add(new THREE.Vector3(0.55, -0.95, 0.6).multiplyScalar(size * 1.05));
  const controls = new OrbitControls(camera, canvas);
  controls.target.copy(centre);
  controls.update();
  const grid = new THREE.GridHelper(Math.ceil(size * 1.2), Math.min(40, Math.ceil(size * 1.2)), 0xc8ccd2, 0xdde0e4);
  grid.rotation.x = Math.PI / 2;  // into the xy plane
  grid.position.set(centre.x, centre.y, bmin.z - 0.05 * size);
  world.add(grid);
  const axes = new THREE.AxesHelper(0.15 * size);
  axes.position.copy(grid.position);
  world.add(axes);

  // Gamma (black), the cylinder alpha1 = 0 and the surface alpha2 = 0.
  const curveGroup = new THREE.Group(), surfaces = new THREE.Group();
  const cz = scene.curve.cylinder_z;
  for (const loop of scene.curve.gamma) {
    const pts = [];
    for (let k = 0; k < loop.points.length; k += 3) pts.push(new THREE.Vector3(loop.points[k], loop.points[k + 1], loop.points[k + 2]));
    if (pts.length < 2) continue;
    const path = new THREE.CatmullRomCurve3(pts, loop.closed);
    curveGroup.add(new THREE.Mesh(new THREE.TubeGeometry(path, Math.min(2000, pts.length * 2), Math.min(0.006 * size, 0.5 * ra), 6, loop.closed),
      new THREE.MeshBasicMaterial({ color: 0x000000 })));
    // alpha1 = 0: the xy trace extruded over z in cylinder_z.
    const m = pts.length + (loop.closed ? 1 : 0), v = new Float32Array(m * 2 * 3), idx = [];
    for (let k = 0; k < m; ++k) {
      const p = pts[k % pts.length];
      v.set([p.x, p.y, cz[0], p.x, p.y, cz[1]], 6 * k);
      if (k + 1 < m) idx.push(2 * k, 2 * k + 2, 2 * k + 1, 2 * k + 1, 2 * k + 2, 2 * k + 3);
    }
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(v, 3));
    g.setIndex(idx);
    g.computeVertexNormals();
    surfaces.add(new THREE.Mesh(g, new THREE.MeshStandardMaterial({ color: 0x3a86ff, transparent: true, opacity: 0.18, side: THREE.DoubleSide, depthWrite: false })));
  }
  // Gamma coloured by idle time (summary.json's surveillance): one short tube
  // per bin, dark blue (idle 0) to red (the longest idle time), grey when open,
  // a band just below Gamma's black line (which stays visible).
  const idleGroup = new THREE.Group();
  if (scene.curve.idle) {
    const id = scene.curve.idle, n = id.max_idle.length, top = Math.max(id.top, 1e-9);
    const tube = Math.min(0.006 * size, 0.5 * ra), below = new THREE.Vector3(0, 0, -3 * tube);
    const ramp = (u) => new THREE.Color().setHSL(0.66 * (1 - u), 0.9, 0.45);
    for (let k = 0; k < n; ++k) {
      const k1 = (k + 1) % n;
      const a = new THREE.Vector3(id.points[3 * k], id.points[3 * k + 1], id.points[3 * k + 2]).add(below);
      const b = new THREE.Vector3(id.points[3 * k1], id.points[3 * k1 + 1], id.points[3 * k1 + 2]).add(below);
      const colour = id.max_idle[k] === null ? new THREE.Color(0x999999) : ramp(Math.min(1, id.max_idle[k] / top));
      idleGroup.add(new THREE.Mesh(new THREE.TubeGeometry(new THREE.LineCurve3(a, b), 1, 1.5 * tube, 6, false),
        new THREE.MeshBasicMaterial({ color: colour })));
    }
    curveGroup.add(idleGroup);
    const legend = document.getElementById('idle-legend');
    if (legend) {
      legend.textContent = `\u0393 by idle time: blue 0 s \u2192 red ${id.top.toFixed(1)} s` +
        (id.ideal_idle !== null ? ` (even spacing ${id.ideal_idle.toFixed(1)} s)` : '') + ', grey open';
      legend.hidden = false;
    }
  }
  {
    const sf = scene.curve.surface, g = new THREE.BufferGeometry(), v = new Float32Array(sf.nx * sf.ny * 3), idx = [];
    for (let j = 0; j < sf.ny; ++j) for (let i = 0; i < sf.nx; ++i) {
      const o = j * sf.nx + i;
      v.set([sf.x_min + (sf.x_max - sf.x_min) * i / (sf.nx - 1), sf.y_min + (sf.y_max - sf.y_min) * j / (sf.ny - 1), sf.z[o]], 3 * o);
      if (i + 1 < sf.nx && j + 1 < sf.ny) idx.push(o, o + 1, o + sf.nx, o + 1, o + sf.nx + 1, o + sf.nx);
    }
    g.setAttribute('position', new THREE.BufferAttribute(v, 3));
    g.setIndex(idx);
    g.computeVertexNormals();
    surfaces.add(new THREE.Mesh(g, new THREE.MeshStandardMaterial({ color: 0xfb8500, transparent: true, opacity: 0.22, side: THREE.DoubleSide, depthWrite: false })));
  }
  world.add(curveGroup, surfaces);

  // Robots: instanced spheres of radius r_i, and r~ translucent.
  const seg = N > 2000 ? [8, 6] : N > 200 ? [12, 8] : [24, 16];
  const bodies = new THREE.InstancedMesh(new THREE.SphereGeometry(1, ...seg), new THREE.MeshStandardMaterial({ roughness: 0.5 }), N);
  const halos = new THREE.InstancedMesh(new THREE.SphereGeometry(1, ...seg),
    new THREE.MeshStandardMaterial({ color: 0x6c8ebf, transparent: true, opacity: 0.13, depthWrite: false }), N);
  bodies.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
  halos.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
  bodies.frustumCulled = halos.frustumCulled = false;
  for (let i = 0; i < N; ++i) bodies.setColorAt(i, STATE_COLOURS[FREE]);
  world.add(halos, bodies);
  // Large teams: every robot also as a point of at least 3 px, so that a
  // robot far smaller than a pixel still shows (its state colour).
  const dotPos = new Float32Array(N * 3), dotCol = new Float32Array(N * 3);
  const dotGeom = new THREE.BufferGeometry();
  dotGeom.setAttribute('position', new THREE.BufferAttribute(dotPos, 3).setUsage(THREE.DynamicDrawUsage));
  dotGeom.setAttribute('color', new THREE.BufferAttribute(dotCol, 3).setUsage(THREE.DynamicDrawUsage));
  const dots = new THREE.Points(dotGeom, new THREE.PointsMaterial({ size: 3, sizeAttenuation: false, vertexColors: true }));
  dots.frustumCulled = false;
  dots.visible = N > 500;
  world.add(dots);
  if (N > 2000) { halos.visible = false; $('t-aug').checked = false; }

  // Trails: each robot's path up to now, through at most `stride`-spaced frames.
  const perRobot = Math.max(2, Math.min(F, Math.floor(TRAIL_BUDGET / N)));
  const stride = Math.max(1, Math.ceil((F - 1) / (perRobot - 1)));
  const trailFrames = [];
  for (let k = 0; k < F; k += stride) trailFrames.push(k);
  const trailPos = new Float32Array(N * (trailFrames.length + 1) * 2 * 3);
  const trailCol = new Float32Array(trailPos.length);
  const trailGeom = new THREE.BufferGeometry();
  trailGeom.setAttribute('position', new THREE.BufferAttribute(trailPos, 3).setUsage(THREE.DynamicDrawUsage));
  trailGeom.setAttribute('color', new THREE.BufferAttribute(trailCol, 3));
  const trails = new THREE.LineSegments(trailGeom, new THREE.LineBasicMaterial({ vertexColors: true, transparent: true, opacity: N > 500 ? 0.35 : 0.9 }));
  trails.frustumCulled = false;
  world.add(trails);
  const hue = new THREE.Color();
  const segsPerRobot = trailFrames.length;
  for (let i = 0; i < N; ++i) {
    hue.setHSL((i * 0.618034) % 1, 0.55, 0.45);
    for (let q = 0; q < segsPerRobot * 2; ++q) trailCol.set([hue.r, hue.g, hue.b], 3 * (i * segsPerRobot * 2 + q));
  }

  const links = new THREE.LineSegments(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0x457b9d, transparent: true, opacity: 0.6 }));
  links.frustumCulled = false;
  world.add(links);

  // UI state.
  const ui = { t: t0, playing: false, speed: 1, links: N <= LINKS_AUTO_MAX, lastFrame: -1 };
  $('t-links').checked = ui.links;
  const slider = $('time');
  slider.min = t0; slider.max = t1; slider.value = t0;
  const current = new Float32Array(N * 3), states = new Uint8Array(N);
  const m4 = new THREE.Matrix4(), q0 = new THREE.Quaternion(), sc = new THREE.Vector3(), pv = new THREE.Vector3();
  let nLinks = 0, renders = 0;

  function updateTrails(k, w) {
    let o = 0;
    for (let i = 0; i < N; ++i) {
      let px = positions[3 * i], py = positions[3 * i + 1], pz = positions[3 * i + 2];
      for (const f of trailFrames) {
        if (f > k) break;
        if (f === 0) continue;
        const a = (f * N + i) * 3;
        trailPos.set([px, py, pz, positions[a], positions[a + 1], positions[a + 2]], o); o += 6;
        px = positions[a]; py = positions[a + 1]; pz = positions[a + 2];
      }
      trailPos.set([px, py, pz, current[3 * i], current[3 * i + 1], current[3 * i + 2]], o); o += 6;
    }
    trailGeom.setDrawRange(0, o / 3);
    trailGeom.attributes.position.needsUpdate = true;
  }

  function update() {
    const k = interpolate(positions, times, N, ui.t, current);
    const { w } = frameAt(times, ui.t);
    if (k !== ui.lastFrame) {
      classify(positions.subarray(k * N * 3, (k + 1) * N * 3), modulation, k * N * 3, N, sensing, d1, states);
      for (let i = 0; i < N; ++i) {
        const c = STATE_COLOURS[states[i]];
        bodies.setColorAt(i, c);
        dotCol[3 * i] = c.r; dotCol[3 * i + 1] = c.g; dotCol[3 * i + 2] = c.b;
      }
      bodies.instanceColor.needsUpdate = true;
      dotGeom.attributes.color.needsUpdate = true;
    }
    for (let i = 0; i < N; ++i) {
      pv.set(current[3 * i], current[3 * i + 1], current[3 * i + 2]);
      m4.compose(pv, q0, sc.setScalar(radius[i])); bodies.setMatrixAt(i, m4);
      m4.compose(pv, q0, sc.setScalar(ra)); halos.setMatrixAt(i, m4);
    }
    bodies.instanceMatrix.needsUpdate = halos.instanceMatrix.needsUpdate = true;
    if (dots.visible) { dotPos.set(current); dotGeom.attributes.position.needsUpdate = true; }
    if (trails.visible) updateTrails(k, w);
    if (ui.links) {
      const l = sensingLinks(current, N, sensing, maxR, LINKS_LIMIT);
      const v = new Float32Array(l.length * 3);
      for (let q = 0; q < l.length; ++q) v.set(current.subarray(3 * l[q], 3 * l[q] + 3), 3 * q);
      links.geometry.setAttribute('position', new THREE.BufferAttribute(v, 3));
      nLinks = l.length / 2;
    }
    links.visible = ui.links;
    ui.lastFrame = k;
    slider.value = ui.t;
    $('tlabel').textContent = `t = ${ui.t.toFixed(2)} s`;
    let nf = 0, ny = 0, ne = 0;
    for (let i = 0; i < N; ++i) states[i] === FREE ? ++nf : states[i] === YIELDING ? ++ny : ++ne;
    $('info').textContent = `${N} robots: ${nf} free, ${ny} yielding, ${ne} emergency` + (ui.links ? `, ${nLinks} links` : '');
    charts.redraw();
  }

  const setTime = (t) => { ui.t = Math.min(t1, Math.max(t0, Number(t))); update(); };
  const charts = makeCharts($('charts'), metrics, scene, () => ui.t, setTime);

  slider.addEventListener('input', () => { ui.playing = false; $('play').innerHTML = '&#9654; play'; setTime(slider.value); });
  const play = () => {
    if (!ui.playing && ui.t >= t1) ui.t = t0;
    ui.playing = !ui.playing;
    $('play').innerHTML = ui.playing ? '&#10074;&#10074; pause' : '&#9654; play';
  };
  $('play').addEventListener('click', play);
  window.addEventListener('keydown', (e) => { if (e.code === 'Space' && e.target.tagName !== 'INPUT') { e.preventDefault(); play(); } });
  $('speed').addEventListener('change', (e) => { ui.speed = Number(e.target.value); });
  $('t-curve').addEventListener('change', (e) => { curveGroup.visible = e.target.checked; });
  $('t-surfaces').addEventListener('change', (e) => { surfaces.visible = e.target.checked; });
  $('t-aug').addEventListener('change', (e) => { halos.visible = e.target.checked; });
  $('t-trails').addEventListener('change', (e) => { trails.visible = e.target.checked; update(); });
  $('t-links').addEventListener('change', (e) => { ui.links = e.target.checked; update(); });
  surfaces.visible = false;

  function resize() {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    renderer.setSize(w, h, false);
    camera.aspect = w / Math.max(1, h);
    camera.updateProjectionMatrix();
  }
  window.addEventListener('resize', resize);
  resize();
  update();

  let last = performance.now();
  renderer.setAnimationLoop((now) => {
    const dt = Math.min(0.25, (now - last) / 1000);
    last = now;
    if (ui.playing) {
      ui.t += dt * ui.speed;
      if (ui.t >= t1) { ui.t = t1; ui.playing = false; $('play').innerHTML = '&#9654; play'; }
      update();
    }
    controls.update();
    renderer.render(world, camera);
    ++renders;
  });

  // For scripts and tests: the replay's current time and robot positions.
  window.viewerState = {
    ready: true,
    robots: N, frames: F, ids: scene.robots.id, times, t0, t1,
    get time() { return ui.t; },
    get frame() { return ui.lastFrame; },
    get renders() { return renders; },
    get links() { return ui.links ? nLinks : 0; },
    positions: () => Array.from(current),
    states: () => Array.from(states),
    setTime,
    play,
    background: BACKGROUND,
  };
}

main().catch((e) => {
  console.error(e);
  document.body.insertAdjacentHTML('afterbegin', `<pre style="color:#b00;padding:8px">perimeter view: ${e.message}</pre>`);
  window.viewerState = { ready: false, error: String(e.message) };
});
