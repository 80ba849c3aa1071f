// SPDX-License-Identifier: MIT
// Linked charts of metrics.csv (uPlot): W (log scale), min distance with
// r_i + r_j (collision), 2 r~ and 2 r~ + eps, sum of speeds with N v_max; a
// cursor line at the replay time; a click sets the replay time.
import uPlot from 'uplot';

/// The reference lines' colours, those of `perimeter plot`
/// (tools/plot/perimeter_plot.py): red only for a collision (matplotlib's
/// tab:red), 2 r~ black dashed, 2 r~ + eps grey dotted, N v_max black dashed.
export const LINE_COLOURS = { collision: '#d62728', twoR: '#222222', twoReps: '#808080', limit: '#222222',
  data: '#1d3557', cursor: '#7b2cbf' };

function cursorPlugin(getTime) {
  return {
    hooks: {
      draw: [(u) => {
        const t = getTime();
        const x = u.valToPos(t, 'x', true);
        if (!Number.isFinite(x)) return;
        const ctx = u.ctx;
        ctx.save();
        ctx.setLineDash([]);
        ctx.strokeStyle = LINE_COLOURS.cursor;
        ctx.lineWidth = 2 * devicePixelRatio;
        ctx.beginPath();
        ctx.moveTo(x, u.bbox.top);
        ctx.lineTo(x, u.bbox.top + u.bbox.height);
        ctx.stroke();
        ctx.restore();
      }],
    },
  };
}

export function makeCharts(container, metrics, scene, getTime, setTime) {
  const t = metrics.t;
  const n = scene.frames.robots;
  const ra = scene.team.augmented_radius, eps = scene.team.epsilon;
  const collide = scene.team.collision_distance;  // r_i + r_j of the largest two bodies (absent in older scenes)
  const width = Math.max(300, container.clientWidth || 390);
  const cst = (v) => t.map(() => v);
  const W = metrics.W.map((v) => (v !== null && v > 0 ? v : null));  // log scale: W = 0 not drawn
  const C = LINE_COLOURS;
  const dist = { title: 'smallest pairwise distance [m]', data: [t, metrics.min_distance, cst(2 * ra), cst(2 * ra + eps)],
    series: [{ label: 'min Δ', stroke: C.data }, { label: '2r~', stroke: C.twoR, dash: [6, 4] },
      { label: '2r~+ε', stroke: C.twoReps, dash: [2, 3] }] };
  if (Number.isFinite(collide)) {
    dist.data.push(cst(collide));
    dist.series.push({ label: 'r_i+r_j (collision)', stroke: C.collision });
  }
  const specs = [
    { title: 'W(t) = Σ V_i (log)', data: [t, W], series: [{ label: 'W', stroke: C.data }], log: true },
    dist,
    { title: 'sum of speeds [m/s]', data: [t, metrics.sum_speed, cst(n * scene.team.v_max)],
      series: [{ label: 'Σ|v|', stroke: C.data }, { label: 'N v_max', stroke: C.limit, dash: [6, 4] }] },
  ];
  const plots = [];
  for (const s of specs) {
    const title = document.createElement('div');
    title.className = 'chart-title';
    title.textContent = s.title;
    container.appendChild(title);
    const div = document.createElement('div');
    container.appendChild(div);
    const opts = {
      width, height: 150,
      scales: { x: { time: false }, y: s.log ? { distr: 3 } : {} },
      axes: [{ label: 't [s]', size: 36 },
        { size: 60, ...(s.log ? { values: (u, vals) => vals.map((v) => (v == null ? '' : v.toExponential(0))) } : {}) }],
      series: [{ label: 't' }, ...s.series.map((x) => ({ width: 1.5, ...x }))],
      cursor: { sync: { key: 'perimeter' } },
      legend: { show: true },
      plugins: [cursorPlugin(getTime)],
    };
    const u = new uPlot(opts, s.data, div);
    u.over.addEventListener('click', () => {
      const left = u.cursor.left;
      if (left !== undefined && left >= 0) setTime(u.posToVal(left, 'x'));
    });
    plots.push(u);
  }
  return { redraw: () => plots.forEach((u) => u.redraw(false, false)), plots };
}
