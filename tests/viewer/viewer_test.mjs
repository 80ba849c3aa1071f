// SPDX-License-Identifier: MIT
// End-to-end test of `perimeter view` in real headless Chromium (Debian's
// /usr/bin/chromium, driven by playwright-core from viewer/node_modules).
//
//   node viewer_test.mjs PERIMETER_EXE SOURCE_DIR WORK_DIR small|large
//
// small: the built-in six-robot run. Opens the page, checks the 3D canvas
//   is drawn (pixels that are not background, Gamma's black), moves the
//   time slider with the mouse and checks the robots' positions against
//   trajectory.csv (read here independently), their state colours against
//   an O(N^2) reimplementation of the rule, plays, saves screenshots, and
//   stops the server with SIGTERM.
// large: a 5000-robot run: the page loads and renders within a time limit.
import { spawn, execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import os from 'node:os';

const [exe, src, work, mode = 'small'] = process.argv.slice(2);
const require = createRequire(path.join(src, 'viewer', 'package.json'));
const { chromium } = require('playwright-core');

let failures = 0, passes = 0;
function check(ok, what) {
  if (ok) { ++passes; console.log(`ok   ${what}`); } else { ++failures; console.log(`FAIL ${what}`); }
}

// trajectory.csv -> frames [{t, rows: [{id, x, y, z, phi, lambda, rho}]}]
function readTrajectory(file) {
  const lines = fs.readFileSync(file, 'utf8').trim().split('\n').slice(1);
  const frames = [];
  for (const line of lines) {
    const f = line.split(',').map(Number);
    const t = f[0];
    if (!frames.length || frames[frames.length - 1].t !== t) frames.push({ t, rows: [] });
    frames[frames.length - 1].rows.push({ id: f[1], x: f[2], y: f[3], z: f[4], phi: f[10], lambda: f[11], rho: f[12] });
  }
  return frames;
}

function startServer(runDir) {
  return new Promise((resolve, reject) => {
    const p = spawn(exe, ['view', runDir, '--port', '0', '--no-open'], { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '', err = '';
    const timer = setTimeout(() => reject(new Error(`no URL printed in 60 s: ${out} ${err}`)), 60000);
    p.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/serving (http:\/\/127\.0\.0\.1:(\d+)\/)/);
      if (m) { clearTimeout(timer); resolve({ proc: p, url: m[1], out: () => out, err: () => err }); }
    });
    p.stderr.on('data', (d) => { err += d; });
    p.on('exit', (code) => reject(new Error(`perimeter view exited ${code}: ${err}`)));
  });
}

function stopServer(server) {
  return new Promise((resolve) => {
    const t0 = Date.now();
    server.proc.removeAllListeners('exit');
    server.proc.on('exit', (code, signal) => resolve({ code, signal, ms: Date.now() - t0 }));
    server.proc.kill('SIGTERM');
  });
}

async function launch() {
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'perimeter-chromium-'));
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: '/usr/bin/chromium',
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync',
      '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
    viewport: { width: 1280, height: 760 },
  });
  return { context, userDataDir };
}

// Pixels of the WebGL canvas (preserveDrawingBuffer) that differ from the
// background, and those that are near black (Gamma).
async function canvasPixels(page) {
  return page.evaluate(() => {
    const c = document.getElementById('scene');
    const o = document.createElement('canvas');
    o.width = c.width; o.height = c.height;
    const g = o.getContext('2d');
    g.drawImage(c, 0, 0);
    const d = g.getImageData(0, 0, o.width, o.height).data;
    const bg = window.viewerState.background, br = (bg >> 16) & 255, bgG = (bg >> 8) & 255, bb = bg & 255;
    let other = 0, black = 0, green = 0, hash = 0;
    for (let i = 0; i < d.length; i += 4) {
      const r = d[i], gg = d[i + 1], b = d[i + 2];
      if (Math.abs(r - br) + Math.abs(gg - bgG) + Math.abs(b - bb) > 30) ++other;
      if (r + gg + b < 60) ++black;
      if (gg > r + 40 && gg > b + 40) ++green;
      hash = (hash * 31 + r + 7 * gg + 13 * b) | 0;
    }
    return { total: d.length / 4, other, black, green, hash };
  });
}

function expectedStates(frame, scene) {
  const ra = scene.team.augmented_radius, d1 = 2 * ra + scene.team.epsilon, R = scene.robots.sensing_radius;
  const rows = frame.rows;
  return rows.map((a, i) => {
    for (let j = 0; j < rows.length; ++j) {
      if (j === i) continue;
      const d = Math.hypot(a.x - rows[j].x, a.y - rows[j].y, a.z - rows[j].z);
      if (d <= R[i] && d < d1) return 2;  // emergency: theta < 1 (Def. 4)
    }
    return a.phi < 1 || a.lambda < 1 || a.rho < 1 ? 1 : 0;  // yielding (Def. 6) / free
  });
}

async function small() {
  const runDir = path.join(work, 'run6');
  fs.rmSync(runDir, { recursive: true, force: true });
  execFileSync(exe, ['run', '--out', runDir, '--quiet', '--log-every', '5'], { stdio: ['ignore', 'ignore', 'ignore'] });
  const traj = readTrajectory(path.join(runDir, 'trajectory.csv'));
  // Bad input: exit 2 with a message naming what is wrong.
  const bad = (args) => { try { execFileSync(exe, args, { stdio: 'pipe' }); return { code: 0, err: '' }; } catch (e) { return { code: e.status, err: String(e.stderr) }; } };
  let r = bad(['view', path.join(work, 'no-such-run'), '--no-open']);
  check(r.code === 2 && /: not a folder/.test(r.err), 'view of a missing folder: exit 2, "not a folder"');
  fs.mkdirSync(path.join(work, 'empty-run'), { recursive: true });
  r = bad(['view', path.join(work, 'empty-run'), '--no-open']);
  check(r.code === 2 && /scenario\.yaml/.test(r.err), 'view of a folder without scenario.yaml: exit 2 naming it');
  r = bad(['view', runDir, '--port', '70000', '--no-open']);
  check(r.code === 2 && /--port/.test(r.err), 'view --port 70000: exit 2 naming --port');
  const server = await startServer(runDir);
  const scene = await (await fetch(server.url + 'api/scene.json')).json();
  check(scene.frames.count === traj.length && scene.frames.robots === 6, `scene: ${scene.frames.count} frames of 6 robots`);

  const { context, userDataDir } = await launch();
  const page = context.pages()[0] ?? await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('request', (r) => { if (!r.url().startsWith(server.url)) errors.push(`request off the server: ${r.url()}`); });
  const t0 = Date.now();
  await page.goto(server.url);
  await page.waitForFunction(() => window.viewerState && (window.viewerState.ready === false || window.viewerState.renders >= 3), null, { timeout: 60000 });
  const ready = await page.evaluate(() => window.viewerState.ready);
  check(ready === true, `page ready in ${Date.now() - t0} ms`);
  if (!ready) throw new Error(await page.evaluate(() => window.viewerState.error));

  const px0 = await canvasPixels(page);
  check(px0.other > 0.02 * px0.total, `canvas drawn: ${px0.other} of ${px0.total} pixels not background`);
  check(px0.black > 100, `Gamma drawn in black: ${px0.black} pixels`);
  check(px0.green > 50, `free robots drawn in green: ${px0.green} pixels`);

  // At t0 the viewer shows the first logged step.
  const near = (p, rows, tol) => rows.every((r, i) =>
    Math.abs(p[3 * i] - r.x) < tol && Math.abs(p[3 * i + 1] - r.y) < tol && Math.abs(p[3 * i + 2] - r.z) < tol);
  const ids = await page.evaluate(() => window.viewerState.ids);
  check(JSON.stringify(ids) === JSON.stringify(traj[0].rows.map((r) => r.id)), 'robot ids in trajectory order');
  const p0 = await page.evaluate(() => window.viewerState.positions());
  check(near(p0, traj[0].rows, 1e-5), 'positions at t = 0 are trajectory.csv\'s first step');
  check(JSON.stringify(await page.evaluate(() => window.viewerState.states())) === JSON.stringify(expectedStates(traj[0], scene)),
    'states at t = 0 as the rule gives (all free)');

  // The min-distance chart's reference lines use plot's colours: red only for a collision
  // (matplotlib's tab:red, asked of Debian's matplotlib here), 2 r~ in another colour.
  const tabRed = execFileSync('/usr/bin/python3', ['-c',
    'import matplotlib.colors as c; print(",".join(str(round(255 * v)) for v in c.to_rgb("tab:red")))']).toString().trim();
  const legend = await page.evaluate(() => [...document.querySelectorAll('.u-legend .u-series')].map((tr) => {
    const m = tr.querySelector('.u-marker'), l = tr.querySelector('.u-label');
    return { label: l ? l.textContent : '', colour: m ? getComputedStyle(m).borderColor : '' };
  }));
  const rgbOf = (c) => (c.match(/\d+/g) || []).slice(0, 3).map(Number);
  const isRed = ([r, g, b]) => r > 150 && g < 110 && b < 110;
  const twoR = legend.find((e) => e.label === '2r~'), coll = legend.find((e) => e.label.startsWith('r_i+r_j'));
  check(twoR && !isRed(rgbOf(twoR.colour)), `2r~ line not red in the chart: ${twoR && twoR.colour}`);
  check(coll && rgbOf(coll.colour).join(',') === tabRed, `collision line r_i+r_j in plot's red (${tabRed}): ${coll && coll.colour}`);
  check(legend.filter((e) => e.label !== 'r_i+r_j (collision)' && e.label !== 't').every((e) => !isRed(rgbOf(e.colour))),
    'no other chart line is red: ' + legend.map((e) => `${e.label} ${e.colour}`).join('; '));
  // and the canvas draws it: pixels of that red in the min-distance chart (the second)
  const redPx = await page.evaluate((rgb) => {
    const c = document.querySelectorAll('.uplot canvas')[1];
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let k = 0; k < d.length; k += 4) if (Math.abs(d[k] - rgb[0]) < 8 && Math.abs(d[k + 1] - rgb[1]) < 8 && Math.abs(d[k + 2] - rgb[2]) < 8) n++;
    return n;
  }, tabRed.split(',').map(Number));
  check(redPx > 50, `the collision line drawn in the min-distance chart: ${redPx} pixels`);

  // Move the slider with the mouse to 40% of its length.
  const box = await page.locator('#time').boundingBox();
  await page.mouse.click(box.x + 0.4 * box.width, box.y + box.height / 2);
  await page.waitForTimeout(300);
  const T = await page.evaluate(() => window.viewerState.time);
  const t1 = traj[traj.length - 1].t;
  check(T > 0.3 * t1 && T < 0.5 * t1, `slider moved the replay to t = ${T.toFixed(3)} s`);
  // Independent interpolation of trajectory.csv at T.
  let k = 0;
  while (k + 1 < traj.length && traj[k + 1].t <= T) ++k;
  const w = k + 1 < traj.length ? (T - traj[k].t) / (traj[k + 1].t - traj[k].t) : 0;
  const expect = traj[k].rows.map((r, i) => {
    const s = traj[Math.min(k + 1, traj.length - 1)].rows[i];
    return { x: r.x + w * (s.x - r.x), y: r.y + w * (s.y - r.y), z: r.z + w * (s.z - r.z) };
  });
  const pT = await page.evaluate(() => window.viewerState.positions());
  check(near(pT, expect, 1e-4), 'positions at the slider time match trajectory.csv (interpolated)');
  const moved = traj[0].rows.map((r, i) => Math.hypot(pT[3 * i] - r.x, pT[3 * i + 1] - r.y, pT[3 * i + 2] - r.z));
  check(Math.min(...moved) > 0.3, `every robot moved: at least ${Math.min(...moved).toFixed(2)} m`);
  await page.waitForTimeout(200);
  const pxT = await canvasPixels(page);
  check(pxT.hash !== px0.hash && pxT.other > 0.02 * pxT.total, 'the canvas was redrawn after the slider moved');
  await page.screenshot({ path: path.join(work, 'viewer_6.png') });

  // States at every 40th logged step against the rule, recomputed here.
  let statesOk = true, yielded = 0;
  for (let f = 0; f < traj.length; f += 40) {
    const got = await page.evaluate((t) => { window.viewerState.setTime(t); return window.viewerState.states(); }, traj[f].t);
    const want = expectedStates(traj[f], scene);
    if (JSON.stringify(got) !== JSON.stringify(want)) { statesOk = false; console.log(`  t = ${traj[f].t}: got ${got}, want ${want}`); }
    yielded += want.filter((s) => s > 0).length;
  }
  check(statesOk, `states (free/yielding/emergency) at ${Math.ceil(traj.length / 40)} steps as the rule gives (${yielded} robot-steps not free)`);
  // Sensing links (on by default for 6 robots): the pairs within R_i or R_j.
  let linksOk = true, linked = 0;
  for (let f = 0; f < traj.length; f += 60) {
    const got = await page.evaluate((t) => { window.viewerState.setTime(t); return window.viewerState.links; }, traj[f].t);
    const r = traj[f].rows, R = scene.robots.sensing_radius;
    let want = 0;
    for (let i = 0; i < r.length; ++i) for (let j = i + 1; j < r.length; ++j) {
      const d = Math.hypot(r[i].x - r[j].x, r[i].y - r[j].y, r[i].z - r[j].z);
      if (d <= R[i] || d <= R[j]) ++want;
    }
    if (got !== want) { linksOk = false; console.log(`  t = ${traj[f].t}: ${got} links, want ${want}`); }
    linked += want;
  }
  check(linksOk && linked > 0, `sensing links as the distances give (${linked} over the sampled steps)`);

  // Surfaces on, at t = 5 s: a screenshot for the eye.
  await page.evaluate(() => window.viewerState.setTime(5));
  await page.locator('#t-surfaces').check();
  await page.waitForTimeout(200);
  const pxS = await canvasPixels(page);
  check(pxS.other > pxT.other, `surfaces drawn: ${pxS.other} > ${pxT.other} non-background pixels`);
  await page.screenshot({ path: path.join(work, 'viewer_6_surfaces.png') });

  // Play at 10x for ~0.6 s: time advances.
  await page.selectOption('#speed', '10');
  await page.locator('#play').click();
  await page.waitForTimeout(600);
  const Tp = await page.evaluate(() => window.viewerState.time);
  check(Tp > 5.5 && Tp < t1, `play advances the replay: t = 5 -> ${Tp.toFixed(2)} s`);
  check(errors.length === 0, `no page errors or off-server requests${errors.length ? ': ' + errors.join(' | ') : ''}`);

  await context.close();
  fs.rmSync(userDataDir, { recursive: true, force: true });
  const stop = await stopServer(server);
  check(stop.code === 0 && /stopped/.test(server.out()), `server stopped cleanly on SIGTERM in ${stop.ms} ms (exit ${stop.code})`);
}

async function large() {
  const n = 5000;
  const runDir = path.join(work, 'run5000');
  fs.rmSync(runDir, { recursive: true, force: true });
  // 5000 robots at random in a disc of radius 90 m around a circle of radius 30 m.
  const yaml = `name: random5000
curve: {alpha1: "x^2 + y^2 - 900", phi: "0.02*(x^2 + y^2) - 3", sigma: 1}
team:
  augmented_radius: 0.65
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  generate: {layout: random, count: ${n}, radius: 90, center: [0, 0, 0], z_range: [-1, 1], seed: 3}
control: {v_max: 0.5}
simulation: {dt: 0.05, duration: 10}
`;
  fs.mkdirSync(work, { recursive: true });
  const sc = path.join(work, 'ring5000.yaml');
  fs.writeFileSync(sc, yaml);
  const tr = Date.now();
  execFileSync(exe, ['run', sc, '--out', runDir, '--quiet', '--log-every', '10'], { stdio: ['ignore', 'ignore', 'inherit'] });
  console.log(`  run: ${Date.now() - tr} ms`);
  const ts = Date.now();
  const server = await startServer(runDir);
  console.log(`  server up: ${Date.now() - ts} ms`);
  const { context, userDataDir } = await launch();
  const page = context.pages()[0] ?? await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  const t0 = Date.now();
  await page.goto(server.url);
  await page.waitForFunction(() => window.viewerState && (window.viewerState.ready === false || window.viewerState.renders >= 2), null, { timeout: 90000 });
  const loadMs = Date.now() - t0;
  const st = await page.evaluate(() => ({ ready: window.viewerState.ready, robots: window.viewerState.robots, links: window.viewerState.links }));
  check(st.ready && st.robots === n, `${n} robots loaded and drawn in ${loadMs} ms`);
  check(loadMs < 30000, 'within 30 s on the 2-core test machine');
  check(st.links === 0, 'sensing links off by default for a large team');
  const px = await canvasPixels(page);
  check(px.other > 0.005 * px.total, `canvas drawn: ${px.other} pixels not background`);
  // Playing: frames per second while every robot moves.
  await page.selectOption('#speed', '5');
  const r0 = await page.evaluate(() => { window.viewerState.play(); return window.viewerState.renders; });
  await page.waitForTimeout(2000);
  const r1 = await page.evaluate(() => window.viewerState.renders);
  const fps = (r1 - r0) / 2;
  check(fps >= 0.5, `plays at ${fps.toFixed(1)} frames/s (software WebGL, no GPU)`);
  check(await page.evaluate(() => window.viewerState.time) > 0, 'time advanced while playing');
  await page.screenshot({ path: path.join(work, 'viewer_5000.png') });
  check(errors.length === 0, `no page errors${errors.length ? ': ' + errors.join(' | ') : ''}`);
  await context.close();
  fs.rmSync(userDataDir, { recursive: true, force: true });
  const stop = await stopServer(server);
  check(stop.code === 0, `server stopped on SIGTERM (exit ${stop.code})`);
}

fs.mkdirSync(work, { recursive: true });
const watchdog = setTimeout(() => { console.log('FAIL timed out'); process.exit(1); }, 170000);
try {
  await (mode === 'large' ? large() : small());
} catch (e) {
  ++failures;
  console.log(`FAIL ${e.stack || e}`);
}
clearTimeout(watchdog);
console.log(`${passes} passed, ${failures} failed`);
process.exit(failures ? 1 : 0);
