// SPDX-License-Identifier: MIT
// Pure helpers of the viewer (no DOM, no three.js): frames, neighbours and
// the robots' display state. Importable from node for tests.

export const FREE = 0, YIELDING = 1, EMERGENCY = 2;

/// The body of /api/frames.bin: float32 positions [frame][robot][3], then
/// uint8 modulation [frame][robot][phi, lambda, rho] (0 = 0, 255 = 1).
export function decodeFrames(buffer, frames, robots) {
  const n = frames * robots * 3;
  if (buffer.byteLength !== n * 4 + n) throw new Error(`frames.bin: ${buffer.byteLength} bytes, expected ${n * 5}`);
  return { positions: new Float32Array(buffer, 0, n), modulation: new Uint8Array(buffer, n * 4, n) };
}

/// Index k of the last frame with times[k] <= t (clamped), and the weight
/// of frame k + 1 for linear interpolation.
export function frameAt(times, t) {
  const last = times.length - 1;
  if (t <= times[0] || last === 0) return { k: 0, w: 0 };
  if (t >= times[last]) return { k: last, w: 0 };
  let lo = 0, hi = last;
  while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (times[mid] <= t) lo = mid; else hi = mid; }
  return { k: lo, w: (t - times[lo]) / (times[lo + 1] - times[lo]) };
}

/// Positions at time t (linear between kept frames) into out (Float32Array 3N).
export function interpolate(positions, times, robots, t, out) {
  const { k, w } = frameAt(times, t);
  const a = k * robots * 3;
  if (w === 0) { out.set(positions.subarray(a, a + robots * 3)); return k; }
  const b = a + robots * 3;
  for (let i = 0; i < robots * 3; ++i) out[i] = positions[a + i] + w * (positions[b + i] - positions[a + i]);
  return k;
}

/// Calls visit(i, j, d2) once for each unordered pair closer than cell
/// (a uniform grid of that cell size: linear in N for a spread-out team).
export function forPairsWithin(pos, robots, cell, visit) {
  const inv = 1 / cell;
  const grid = new Map();
  const key = (x, y, z) => (x * 73856093) ^ (y * 19349663) ^ (z * 83492791);
  const cx = new Int32Array(robots), cy = new Int32Array(robots), cz = new Int32Array(robots);
  for (let i = 0; i < robots; ++i) {
    cx[i] = Math.floor(pos[3 * i] * inv); cy[i] = Math.floor(pos[3 * i + 1] * inv); cz[i] = Math.floor(pos[3 * i + 2] * inv);
    const k = key(cx[i], cy[i], cz[i]);
    let list = grid.get(k); if (!list) grid.set(k, list = []); list.push(i);
  }
  const c2 = cell * cell;
  for (let i = 0; i < robots; ++i) {
    for (let dx = -1; dx <= 1; ++dx) for (let dy = -1; dy <= 1; ++dy) for (let dz = -1; dz <= 1; ++dz) {
      const list = grid.get(key(cx[i] + dx, cy[i] + dy, cz[i] + dz));
      if (!list) continue;
      for (const j of list) {
        if (j <= i || cx[j] !== cx[i] + dx || cy[j] !== cy[i] + dy || cz[j] !== cz[i] + dz) continue;  // hash collisions
        const ex = pos[3 * j] - pos[3 * i], ey = pos[3 * j + 1] - pos[3 * i + 1], ez = pos[3 * j + 2] - pos[3 * i + 2];
        const d2 = ex * ex + ey * ey + ez * ez;
        if (d2 < c2) visit(i, j, d2);
      }
    }
  }
}

/// Display state of each robot at one logged frame (into states, Uint8Array N):
///  EMERGENCY when some neighbour j it detects (Delta_ij <= R_i, Def. 1) is
///    closer than d1 = 2 r~ + eps, i.e. delta*_ij < 1 and theta_i < 1 (Def. 4);
///    then phi = lambda = 0 at contact (Delta <= 2 r~) and rho keeps the
///    robot circulating (eq. 5);
///  YIELDING otherwise when phi, lambda or rho < 1 (a neighbour with
///    priority is near: some xi < 1, Def. 6);
///  FREE when phi = lambda = rho = 1.
/// This is ControlOutput::state of the controller. phi = lambda = 0 alone
/// does not tell an emergency stop: with R_i < 2 r~ + eps (the paper's
/// Sec. 5.3) yielding gives xi = 0 too, hence the distance test.
export function classify(pos, mod, frameOffset, robots, sensing, d1, states) {
  states.fill(FREE);
  for (let i = 0; i < robots; ++i) {
    const o = frameOffset + 3 * i;
    if (mod[o] < 255 || mod[o + 1] < 255 || mod[o + 2] < 255) states[i] = YIELDING;
  }
  forPairsWithin(pos, robots, d1, (i, j, d2) => {
    const d = Math.sqrt(d2);
    if (d < d1 && d <= sensing[i]) states[i] = EMERGENCY;
    if (d < d1 && d <= sensing[j]) states[j] = EMERGENCY;
  });
  return states;
}

/// Directed sensing links i -> j (Delta_ij <= R_i) as a flat index list.
export function sensingLinks(pos, robots, sensing, maxR, limit) {
  const out = [];
  forPairsWithin(pos, robots, maxR * (1 + 1e-9), (i, j, d2) => {
    if (out.length >= 2 * limit) return;
    const d = Math.sqrt(d2);
    if (d <= sensing[i] || d <= sensing[j]) out.push(i, j);
  });
  return out;
}

/// metrics.csv text -> columns (empty fields -> null).
export function parseMetrics(text) {
  const lines = text.trim().split('\n');
  const head = lines[0].split(',');
  const cols = Object.fromEntries(head.map((h) => [h, []]));
  for (let r = 1; r < lines.length; ++r) {
    const f = lines[r].split(',');
    head.forEach((h, c) => cols[h].push(f[c] === '' || f[c] === undefined ? null : Number(f[c])));
  }
  return cols;
}
