// SPDX-License-Identifier: MIT
// Reads an MCAP file written by `perimeter export` with an independent
// reader (npm's @mcap/core, both its stream and its indexed reader) and
// checks every message against the run folder it came from:
//   - /metrics/W, /metrics/min_distance, /metrics/sum_speed: one message per
//     metrics.csv row (min_distance: rows where it is set), log_time =
//     round(t * 1e9) ns, JSON {t, value} equal to the CSV numbers exactly;
//   - /robots: one message per trajectory.csv frame (export with --stride 1),
//     a sphere per row at the row's position, diameter 2 r, coloured by the
//     state recomputed here by brute force over all pairs (emergency stop:
//     a robot within min(R, 2 r~ + eps), Def. 4; yielding: phi, lambda or
//     rho < 1; else free);
//   - /curve: once, at the first time; every point on the paper's Gamma
//     (alpha1 = 0.3x^4 - 0.03x^2y^2 + 0.3y^4 - 1 = 0, z = -0.5(x^2+y^2) - 1);
//   - /robots/poses (foxglove.PosesInFrame) and, per robot, /robot_<id>/pose
//     (foxglove.PoseInFrame): one message per frame, each row's position,
//     and the orientation of vehicle_state.csv's quaternion (quadrotor runs)
//     or identity; /robot_<id>/state (perimeter.RobotState): phi, lambda,
//     rho as trajectory.csv, the state as above, a quadrotor's thrusts,
//     command and errors as vehicle_state.csv; /tf (foxglove.FrameTransforms):
//     world -> robot_<id> at each row with the same orientation;
//   - quadrotor runs: entity "bodies", whose thrust arrows point along b3 =
//     R e3 computed here from the quaternion, 0.3 m long per m g of thrust;
//     the states (spheres' colours) are modulation_state.csv's (the
//     controller saw motion capture, not the logged positions);
//   - every scene and pose message is valid under Foxglove's own JSON schema
//     of foxglove.SceneUpdate / PosesInFrame / PoseInFrame / FrameTransforms
//     (@foxglove/schemas), and the file's embedded schemas use only names
//     and types that those schemas have.
// Usage: node read_mcap.mjs FILE.mcap RUN_DIR NPM_DIR RADIUS AUG_RADIUS EPS SENSING_R [WEIGHT_N]
// (WEIGHT_N: m g of a quadrotor run's vehicles)
import { existsSync, readFileSync } from "node:fs";
import { createRequire } from "node:module";
import path from "node:path";

const [file, runDir, npmDir, radiusS, augS, epsS, sensS, weightS] = process.argv.slice(2);
const require = createRequire(path.join(path.resolve(npmDir), "package.json"));
const { McapStreamReader, McapIndexedReader } = require("@mcap/core");
const foxglove = require("@foxglove/schemas/jsonschema");
const radius = Number(radiusS), aug = Number(augS), eps = Number(epsS), sensing = Number(sensS);

let passed = 0, failed = 0;
const fail = (msg) => { failed++; if (failed <= 20) console.log("FAIL: " + msg); };
const check = (cond, msg) => (cond ? passed++ : fail(msg));
const ns = (t) => BigInt(Math.round(t * 1e9));

function readCsv(p, text = []) {
  const lines = readFileSync(p, "utf8").split("\n").filter((l) => l.length);
  const head = lines[0].split(",");
  return lines.slice(1).map((l) => {
    const f = l.split(",");
    const o = {};
    head.forEach((h, k) => (o[h] = text.includes(h) ? f[k] : f[k] === "" ? null : Number(f[k])));
    return o;
  });
}

// ---- read with the stream reader ----
const bytes = new Uint8Array(readFileSync(file));
const stream = new McapStreamReader({ validateCrcs: true });
stream.append(bytes);
const streamed = { schemas: new Map(), channels: new Map(), messages: [], header: null, footer: null, dataEnd: null };
for (let r; (r = stream.nextRecord()); ) {
  if (r.type === "Header") streamed.header = r;
  else if (r.type === "Schema") streamed.schemas.set(r.id, r);
  else if (r.type === "Channel") streamed.channels.set(r.id, r);
  else if (r.type === "Message") streamed.messages.push(r);
  else if (r.type === "DataEnd") streamed.dataEnd = r;
  else if (r.type === "Footer") streamed.footer = r;
}
check(stream.done(), "stream reader: did not reach the end magic");
check(streamed.header && streamed.header.library === "perimeter", "header library");
check(streamed.footer !== null, "footer read");

// ---- and with the indexed reader (summary, chunk indexes, CRCs) ----
const readable = {
  size: async () => BigInt(bytes.length),
  read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
};
const indexed = await McapIndexedReader.Initialize({ readable });
const byTopic = {};
for (const [id, ch] of indexed.channelsById) byTopic[ch.topic] = id;
const topics = ["/robots", "/curve", "/metrics/W", "/metrics/min_distance", "/metrics/sum_speed"];
for (const t of topics) check(byTopic[t] !== undefined, `channel ${t} in the summary`);
const indexedMessages = [];
for await (const m of indexed.readMessages()) indexedMessages.push(m);
check(indexedMessages.length === streamed.messages.length,
  `indexed reader read ${indexedMessages.length} messages, stream reader ${streamed.messages.length}`);
check(indexed.statistics && indexed.statistics.messageCount === BigInt(streamed.messages.length), "statistics.messageCount");
for (let k = 1; k < indexedMessages.length; k++) {
  if (indexedMessages[k].logTime < indexedMessages[k - 1].logTime) { fail("indexed messages not in time order"); break; }
}
// The same message set from both readers.
const key = (m) => `${m.channelId}/${m.sequence}/${m.logTime}/${Buffer.from(m.data).toString("base64").length}`;
const sset = new Set(streamed.messages.map(key));
check(indexedMessages.every((m) => sset.has(key(m))), "indexed and stream readers see the same messages");

for (const [id, ch] of indexed.channelsById) {
  check(ch.messageEncoding === "json", `${ch.topic}: message encoding json`);
  const s = indexed.schemasById.get(ch.schemaId);
  check(s && s.encoding === "jsonschema", `${ch.topic}: schema encoding jsonschema`);
  if (ch.topic === "/robots" || ch.topic === "/curve") check(s.name === "foxglove.SceneUpdate", `${ch.topic}: schema name`);
}

const dec = new TextDecoder();
const messagesOn = (topic) => streamed.messages.filter((m) => m.channelId === byTopic[topic])
  .map((m) => ({ m, j: JSON.parse(dec.decode(m.data)) }));

// ---- metrics ----
const metrics = readCsv(path.join(runDir, "metrics.csv"));
for (const [topic, col] of [["/metrics/W", "W"], ["/metrics/min_distance", "min_distance"], ["/metrics/sum_speed", "sum_speed"]]) {
  const rows = metrics.filter((r) => r[col] !== null);
  const ms = messagesOn(topic);
  check(ms.length === rows.length, `${topic}: ${ms.length} messages for ${rows.length} rows`);
  let bad = 0;
  rows.forEach((r, k) => {
    const x = ms[k];
    if (!x || x.m.logTime !== ns(r.t) || x.m.publishTime !== ns(r.t) || x.j.t !== r.t || x.j.value !== r[col] ||
        x.m.sequence !== k) bad++;
  });
  check(bad === 0, `${topic}: ${bad} messages differ from metrics.csv in time, sequence or value`);
}

// ---- robots ----
const traj = readCsv(path.join(runDir, "trajectory.csv"));
const frames = [];
for (const r of traj) {
  if (!frames.length || frames[frames.length - 1].t !== r.t) frames.push({ t: r.t, rows: [] });
  frames[frames.length - 1].rows.push(r);
}
const vsPath = path.join(runDir, "vehicle_state.csv");
const quad = existsSync(vsPath);
const vstate = quad ? readCsv(vsPath) : null;
const mstate = quad ? readCsv(path.join(runDir, "modulation_state.csv"), ["state"]) : null;
if (quad) {
  check(vstate.length === traj.length && mstate.length === traj.length, "vehicle_state.csv, modulation_state.csv: a row per trajectory row");
  traj.forEach((r, k) => { r.vs = vstate[k]; r.recorded = mstate[k].state;
    if (vstate[k].t !== r.t || vstate[k].id !== r.id) fail(`vehicle_state.csv row ${k + 2}: t, id differ from trajectory.csv`); });
}
const robots = messagesOn("/robots");
check(robots.length === frames.length, `/robots: ${robots.length} messages for ${frames.length} frames`);
const d1 = 2 * aug + eps, reach = Math.min(d1, sensing);
const colourOf = (c) => (c.r === 0.9 && c.g === 0.1 ? "emergency" : c.r === 1 && c.g === 0.6 ? "yielding" :
  c.r === 0.2 && c.g === 0.75 ? "free" : "?");
let badPos = 0, badState = 0, badTime = 0, states = { free: 0, yielding: 0, emergency: 0 };
frames.forEach((f, k) => {
  const x = robots[k];
  if (!x) return;
  const e = x.j.entities.find((en) => en.id === "robots");
  if (x.m.logTime !== ns(f.t) || BigInt(e.timestamp.sec) * 1000000000n + BigInt(e.timestamp.nsec) !== ns(f.t)) badTime++;
  if (e.spheres.length !== f.rows.length) { badPos++; return; }
  f.rows.forEach((r, i) => {
    const s = e.spheres[i];
    const p = s.pose.position;
    if (p.x !== r.x || p.y !== r.y || p.z !== r.z || s.size.x !== 2 * radius || s.size.z !== 2 * radius) badPos++;
    let estop = false;
    for (let j = 0; j < f.rows.length && !estop; j++) {
      if (j === i) continue;
      const q = f.rows[j];
      const dx = r.x - q.x, dy = r.y - q.y, dz = r.z - q.z;  // q_i - q_j, rounded as the controller does
      const d = Math.sqrt(dx * dx + dy * dy + dz * dz);
      if (d < d1 && d <= reach) estop = true;
    }
    const want = quad ? r.recorded : estop ? "emergency" : r.phi < 1 || r.lambda < 1 || r.rho < 1 ? "yielding" : "free";
    r.want = want;
    states[want]++;
    if (colourOf(s.color) !== want) badState++;
  });
});
check(badTime === 0, `/robots: ${badTime} messages with the wrong time`);
check(badPos === 0, `/robots: ${badPos} spheres differ from trajectory.csv`);
check(badState === 0, `/robots: ${badState} spheres coloured with the wrong state`);

// ---- poses and per-robot state ----
// A kinematic robot is drawn level, turned about z to its heading: the
// direction of its horizontal velocity, the last one while it moves slower
// than 1e-6 m/s in x, y (+x until it first moves). Computed here frame by
// frame from trajectory.csv's vx, vy; compared to 1e-12 (two libm's atan2,
// sin and cos need not round alike), a quadrotor's bit for bit.
{
  const yaw = new Map();
  for (const f of frames) {
    for (const r of f.rows) {
      if (Math.hypot(r.vx, r.vy) > 1e-6) yaw.set(r.id, Math.atan2(r.vy, r.vx));
      const a = yaw.get(r.id) ?? 0;
      r.heading = { x: 0, y: 0, z: Math.sin(0.5 * a), w: Math.cos(0.5 * a) };
    }
  }
}
const quatOf = (r) => (quad ? { x: r.vs.qx, y: r.vs.qy, z: r.vs.qz, w: r.vs.qw } : r.heading);
const sameQ = (a, b) => quad ? a.x === b.x && a.y === b.y && a.z === b.z && a.w === b.w
  : a.x === 0 && a.y === 0 && Math.abs(a.z - b.z) <= 1e-12 && Math.abs(a.w - b.w) <= 1e-12;
let turned = 0;  // kinematic poses that are not identity: the heading is there
for (const f of frames) for (const r of f.rows) if (!quad && Math.abs(r.heading.z) > 0.1) turned++;
check(quad || turned > 0, "kinematic run: no robot ever turned from +x (heading missing?)");
// v rotated by the unit quaternion q: v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z).
function rotate(q, v) {
  const u = [q.x, q.y, q.z], cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const c1 = cross(u, v), c2 = cross(u, c1);
  return [0, 1, 2].map((k) => v[k] + 2 * q.w * c1[k] + 2 * c2[k]);
}
check(byTopic["/robots/poses"] !== undefined, "channel /robots/poses");
const poses = messagesOn("/robots/poses");
check(poses.length === frames.length, `/robots/poses: ${poses.length} messages for ${frames.length} frames`);
let badPose = 0;
frames.forEach((f, k) => {
  const x = poses[k];
  if (!x || x.m.logTime !== ns(f.t) || x.j.frame_id !== "world" || x.j.poses.length !== f.rows.length) { badPose++; return; }
  f.rows.forEach((r, i) => {
    const p = x.j.poses[i];
    if (p.position.x !== r.x || p.position.y !== r.y || p.position.z !== r.z || !sameQ(p.orientation, quatOf(r))) badPose++;
  });
});
check(badPose === 0, `/robots/poses: ${badPose} poses differ from the run folder`);
const ids = frames.length ? frames[0].rows.map((r) => r.id) : [];
// /robots/state (perimeter.RobotStates), any team size: per frame, entry k
// of each array is row k's robot, its phi, lambda, rho, V and state code.
{
  check(byTopic["/robots/state"] !== undefined, "channel /robots/state");
  const sm = byTopic["/robots/state"] !== undefined ? messagesOn("/robots/state") : [];
  check(sm.length === frames.length, `/robots/state: ${sm.length} messages for ${frames.length} frames`);
  const source = sm.length ? sm[0].j.state_source : "";
  let bad = 0;
  frames.forEach((f, k) => {
    const x = sm[k];
    if (!x || x.m.logTime !== ns(f.t) || x.j.t !== f.t || x.j.ids.length !== f.rows.length ||
        x.j.state_source !== source) { bad++; return; }
    f.rows.forEach((r, i) => {
      if (x.j.ids[i] !== r.id || x.j.phi[i] !== r.phi || x.j.lambda[i] !== r.lambda || x.j.rho[i] !== r.rho ||
          x.j.V[i] !== r.alpha1 * r.alpha1 + r.alpha2 * r.alpha2 ||
          x.j.state_code[i] !== ["free", "yielding", "emergency"].indexOf(r.want)) bad++;
    });
  });
  check(bad === 0, `/robots/state: ${bad} entries differ from the run folder`);
  check(["recorded", "re-derived"].includes(source), `/robots/state: state_source ${source}`);
}
// MCAP_PER_ROBOT=0: exported with --per-robot-topics below the team's size,
// so no /tf and no /robot_<id>/... channel at all.
const perRobotAsked = process.env.MCAP_PER_ROBOT !== "0";
if (!perRobotAsked) {
  const extra = [...indexed.channelsById.values()].map((c) => c.topic).filter((t) => t === "/tf" || t.startsWith("/robot_"));
  check(extra.length === 0, `per-robot topics written although not asked for: ${extra.slice(0, 3)}`);
}
let badOne = 0, badState1 = 0, badQuad = 0, perRobot = 0;
const poseMsgs = [];
for (const [i, id] of (perRobotAsked ? ids : []).entries()) {
  const pt = `/robot_${id}/pose`, st = `/robot_${id}/state`;
  if (byTopic[pt] === undefined || byTopic[st] === undefined) { fail(`no ${pt} or ${st}`); continue; }
  perRobot++;
  const pm = messagesOn(pt), sm = messagesOn(st);
  poseMsgs.push(...pm.slice(0, 3));
  if (pm.length !== frames.length || sm.length !== frames.length) { badOne++; continue; }
  frames.forEach((f, k) => {
    const r = f.rows[i], p = pm[k].j, s = sm[k].j;
    if (pm[k].m.logTime !== ns(f.t) || p.pose.position.x !== r.x || p.pose.position.z !== r.z ||
        !sameQ(p.pose.orientation, quatOf(r))) badOne++;
    if (s.id !== id || s.t !== r.t || s.phi !== r.phi || s.lambda !== r.lambda || s.rho !== r.rho ||
        s.alpha1 !== r.alpha1 || s.position.y !== r.y || s.velocity.x !== r.vx || s.state !== r.want ||
        s.state_code !== ["free", "yielding", "emergency"].indexOf(r.want)) badState1++;
    if (quad && (s.thrust !== r.vs.thrust || s.rotor_thrusts[3] !== r.vs.f4 || s.v_cmd.x !== r.vs.vx_cmd ||
        s.velocity_error !== r.vs.velocity_error || s.tilt_deg !== r.vs.tilt_deg || !sameQ(s.attitude, quatOf(r)))) badQuad++;
    if (!quad && s.thrust !== undefined) badQuad++;
  });
}
check(perRobot === (perRobotAsked ? ids.length : 0), `per-robot topics for ${perRobot} of ${ids.length} robots`);
// /tf: world -> robot_<id> at each row, turned by its orientation.
const tf = byTopic["/tf"] !== undefined ? messagesOn("/tf") : [];
check(tf.length === (perRobotAsked ? frames.length : 0), `/tf: ${tf.length} messages for ${frames.length} frames`);
let badTf = 0;
(perRobotAsked ? frames : []).forEach((f, k) => {
  const x = tf[k];
  if (!x || x.m.logTime !== ns(f.t) || x.j.transforms.length !== f.rows.length) { badTf++; return; }
  f.rows.forEach((r, i) => {
    const tr = x.j.transforms[i];
    if (tr.parent_frame_id !== "world" || tr.child_frame_id !== `robot_${r.id}` || tr.translation.x !== r.x ||
        tr.translation.y !== r.y || tr.translation.z !== r.z || !sameQ(tr.rotation, quatOf(r)) ||
        BigInt(tr.timestamp.sec) * 1000000000n + BigInt(tr.timestamp.nsec) !== ns(f.t)) badTf++;
  });
});
check(badTf === 0, `/tf: ${badTf} transforms differ from the run folder`);
check(badOne === 0, `/robot_<id>/pose: ${badOne} messages differ from the run folder`);
check(badState1 === 0, `/robot_<id>/state: ${badState1} messages differ from the run folder`);
check(badQuad === 0, `/robot_<id>/state: ${badQuad} messages differ from vehicle_state.csv`);
if (quad) {
  const weight = Number(weightS);
  let badArrow = 0, nArrow = 0, maxTilt = 0;
  frames.forEach((f, k) => {
    const x = robots[k];
    if (!x) return;
    const e = x.j.entities.find((en) => en.id === "bodies");
    if (!e || e.arrows.length !== f.rows.length || e.cubes.length !== 2 * f.rows.length) { badArrow++; return; }
    f.rows.forEach((r, i) => {
      const a = e.arrows[i];
      const dir = rotate(a.pose.orientation, [1, 0, 0]);       // the arrow's +x
      const b3 = rotate(quatOf(r), [0, 0, 1]);                 // R e3
      const err = Math.hypot(dir[0] - b3[0], dir[1] - b3[1], dir[2] - b3[2]);
      maxTilt = Math.max(maxTilt, Math.acos(Math.min(1, b3[2])) * 180 / Math.PI);
      nArrow++;
      if (err > 1e-12 || Math.abs(a.shaft_length - 0.3 * r.vs.thrust / weight) > 1e-12 ||
          a.pose.position.x !== r.x || !sameQ(e.cubes[2 * i].pose.orientation, quatOf(r))) badArrow++;
    });
  });
  check(nArrow > 0 && badArrow === 0, `bodies: ${badArrow} of ${nArrow} thrust arrows not along b3 = R e3 or of the wrong length`);
  check(maxTilt > 0, "bodies: some vehicle tilts");
}

// ---- curve ----
const curve = messagesOn("/curve");
check(curve.length === 1 && curve[0].m.logTime === ns(frames[0].t), "/curve: one message at the first time");
if (curve.length) {
  const lines = curve[0].j.entities[0].lines;
  let n = 0, worst = 0, worstZ = 0;
  for (const l of lines) {
    check(l.type === 0, "/curve: LINE_STRIP");
    for (const p of l.points) {
      n++;
      const a1 = 0.3 * p.x ** 4 - 0.03 * p.x ** 2 * p.y ** 2 + 0.3 * p.y ** 4 - 1;
      worst = Math.max(worst, Math.abs(a1));
      worstZ = Math.max(worstZ, Math.abs(p.z - (-0.5 * (p.x ** 2 + p.y ** 2) - 1)));
    }
  }
  check(n > 100 && worst < 1e-9 && worstZ < 1e-12, `/curve: ${n} points, max |alpha1| ${worst}, max |z - Phi| ${worstZ}`);
}

// ---- Foxglove's own schema ----
function validate(schema, v, where, errs) {
  if (errs.length > 5) return;
  if (schema.oneOf) {
    if (!schema.oneOf.some((o) => o.const === v)) errs.push(`${where}: ${v} not one of the constants`);
    return;
  }
  const t = schema.type;
  const ok = t === undefined || (t === "object" && v && typeof v === "object" && !Array.isArray(v)) ||
    (t === "array" && Array.isArray(v)) || (t === "string" && typeof v === "string") ||
    (t === "boolean" && typeof v === "boolean") || (t === "number" && typeof v === "number") ||
    (t === "integer" && Number.isInteger(v));
  if (!ok) { errs.push(`${where}: expected ${t}`); return; }
  if (schema.minimum !== undefined && v < schema.minimum) errs.push(`${where}: below minimum`);
  if (schema.maximum !== undefined && v > schema.maximum) errs.push(`${where}: above maximum`);
  if (t === "object") {
    for (const r of schema.required || []) if (!(r in v)) errs.push(`${where}: missing ${r}`);
    for (const k of Object.keys(v)) {
      if (!schema.properties || !(k in schema.properties)) errs.push(`${where}: unknown field ${k}`);
      else validate(schema.properties[k], v[k], `${where}.${k}`, errs);
    }
  }
  if (t === "array" && schema.items) v.forEach((x, k) => validate(schema.items, x, `${where}[${k}]`, errs));
}
let invalid = 0;
for (const x of [...robots.slice(0, 50), ...robots.slice(-5), ...curve]) {
  const errs = [];
  validate(foxglove.SceneUpdate, x.j, "SceneUpdate", errs);
  if (errs.length) { invalid++; if (invalid <= 2) console.log(errs.join("\n")); }
}
check(invalid === 0, `${invalid} scene messages not valid under Foxglove's SceneUpdate schema`);
let invalidPoses = 0;
for (const [schema, list] of [[foxglove.PosesInFrame, [...poses.slice(0, 20), ...poses.slice(-2)]], [foxglove.PoseInFrame, poseMsgs],
  [foxglove.FrameTransforms, [...tf.slice(0, 5), ...tf.slice(-2)]]]) {
  for (const x of list) {
    const errs = [];
    validate(schema, x.j, schema.title, errs);
    if (errs.length) { invalidPoses++; if (invalidPoses <= 2) console.log(errs.join("\n")); }
  }
}
check((poseMsgs.length > 0) === perRobotAsked && invalidPoses === 0, `${invalidPoses} pose messages not valid under Foxglove's PosesInFrame / PoseInFrame / FrameTransforms schemas`);
// Our embedded schema: every property it names exists, with the same type, in Foxglove's.
let ours = JSON.parse(dec.decode(indexed.schemasById.get(indexed.channelsById.get(byTopic["/robots"]).schemaId).data));
function deref(s) { return s && s.$ref ? deref(ours.$defs[s.$ref.split("/").pop()]) : s; }
function subset(a, b, where, errs) {
  a = deref(a);
  if (a.type && b.type && a.type !== b.type) errs.push(`${where}: ${a.type} vs ${b.type}`);
  if (a.type === "integer" && !b.type && b.oneOf) return;  // enums
  for (const k of Object.keys(a.properties || {})) {
    if (!b.properties || !b.properties[k]) errs.push(`${where}.${k}: not in Foxglove's schema`);
    else subset(a.properties[k], b.properties[k], `${where}.${k}`, errs);
  }
  if (a.items && b.items) subset(a.items, b.items, `${where}[]`, errs);
}
const serrs = [];
check(ours.title === "foxglove.SceneUpdate", "embedded schema title");
subset(ours, foxglove.SceneUpdate, "SceneUpdate", serrs);
check(serrs.length === 0, "embedded schema vs Foxglove's: " + serrs.join("; "));
for (const [topic, name] of [["/robots/poses", "PosesInFrame"], [`/robot_${ids[0]}/pose`, "PoseInFrame"], ["/tf", "FrameTransforms"]]) {
  if (byTopic[topic] === undefined) continue;
  const sch = indexed.schemasById.get(indexed.channelsById.get(byTopic[topic]).schemaId);
  check(sch.name === "foxglove." + name, `${topic}: schema name ${sch.name}`);
  ours = JSON.parse(dec.decode(sch.data));
  const e2 = [];
  check(ours.title === "foxglove." + name, `${topic}: embedded schema title`);
  subset(ours, foxglove[name], name, e2);
  // and it requires what Foxglove's requires
  for (const r of foxglove[name].required) if (!(ours.required || []).includes(r)) e2.push(`${name}: does not require ${r}`);
  check(e2.length === 0, `${topic}: embedded schema vs Foxglove's: ` + e2.join("; "));
}

console.log(`read ${streamed.messages.length} messages (${robots.length} scenes; states seen: ` +
  `${states.free} free, ${states.yielding} yielding, ${states.emergency} emergency stop)`);
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
