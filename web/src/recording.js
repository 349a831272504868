// Reader of Weaver run recordings (format: docs/recording.md). Pure functions over plain
// objects and typed arrays: no DOM, no three.js, so node's test runner exercises it directly.

export const FORMAT = 'weaver-recording';
/** The newest version this reader reads; it reads every version from OLDEST_VERSION on. */
export const VERSION = 2;
export const OLDEST_VERSION = 1;
export const POSE_FLOATS = 7;
/** Position change of a row of body_pose_q.moves that marks a jump (int16's lowest value). */
const JUMP = -32768;

const DTYPES = { f32: Float32Array, i32: Int32Array, i16: Int16Array, u16: Uint16Array, u8: Uint8Array };

/** Bytes of a base64 string (a fresh Uint8Array of its own buffer, or a view of node's). */
function base64Bytes(text) {
  // The engine's own decoder where there is one (Chromium 140+, Firefox 133+, Safari 18.2+):
  // several times faster than atob and a byte loop, which took most of the decoding time.
  if (typeof Uint8Array.fromBase64 === 'function') return Uint8Array.fromBase64(text);
  if (typeof atob === 'function') {
    const bin = atob(text);
    const out = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
    return out;
  }
  return new Uint8Array(Buffer.from(text, 'base64'));
}

/** Typed array of a block {dtype, shape, b64}; throws naming `where` on a bad block. */
export function decodeBlock(block, where) {
  if (!block || typeof block !== 'object') throw new Error(`recording: missing block '${where}'`);
  const Type = DTYPES[block.dtype];
  if (!Type) throw new Error(`recording: block '${where}' has unknown dtype '${block.dtype}'`);
  let bytes = base64Bytes(block.b64 ?? '');
  if (bytes.length % Type.BYTES_PER_ELEMENT !== 0) {
    throw new Error(`recording: block '${where}' is not a whole number of values`);
  }
  // A typed array must start at a multiple of its element size: copy the bytes if a view
  // (node's pooled Buffer) does not.
  if (bytes.byteOffset % Type.BYTES_PER_ELEMENT !== 0) bytes = bytes.slice();
  const values = new Type(bytes.buffer, bytes.byteOffset, bytes.length / Type.BYTES_PER_ELEMENT);
  const expected = (block.shape ?? []).reduce((a, b) => a * b, 1);
  if (values.length !== expected) {
    throw new Error(`recording: block '${where}' holds ${values.length} values, shape says ${expected}`);
  }
  return values;
}

function need(obj, key, where) {
  if (obj === null || typeof obj !== 'object' || !(key in obj)) {
    throw new Error(`recording: missing key '${where}${key}'`);
  }
  return obj[key];
}

/**
 * Body poses of `frames.body_pose_q` (docs/recording.md "Quantised body poses") as floats,
 * count x bodies x 7, the same values the C++ reader gives: frame 0 from `start`, then for
 * each bit set in `moved` (frame by frame, body by body) the next row of `moves`: position
 * change (or JUMP: the position is the next row of `jumps`) and quaternion, in steps of
 * p_step and q_step.
 */
export function decodeQuantisedPoses(q, count, bodies) {
  const where = 'frames.body_pose_q.';
  const pStep = need(q, 'p_step', where), qStep = need(q, 'q_step', where);
  if (!(pStep > 0 && qStep > 0)) throw new Error(`recording: bad steps in '${where}' (${pStep}, ${qStep})`);
  const row = bodies * POSE_FLOATS;
  const maskBytes = (bodies + 7) >> 3;
  const start = decodeBlock(need(q, 'start', where), `${where}start`);
  const moved = decodeBlock(need(q, 'moved', where), `${where}moved`);
  const moves = decodeBlock(need(q, 'moves', where), `${where}moves`);
  const jumps = need(q, 'jumps', where);
  if (!Array.isArray(jumps)) throw new Error(`recording: key '${where}jumps' is not a list`);
  let nextJump = 0;
  if (start.length !== row || moved.length !== count * maskBytes || moves.length % POSE_FLOATS !== 0) {
    throw new Error(`recording: '${where}' blocks do not hold ${count} frames of ${bodies} bodies`);
  }
  // Positions as integer steps in doubles: sums of int16 steps on an int32 start stay exact.
  const now = new Float64Array(bodies * 3);
  const out = new Float32Array(count * row);
  for (let b = 0; b < bodies && count > 0; b++) {
    for (let k = 0; k < 3; k++) now[3 * b + k] = start[POSE_FLOATS * b + k];
    for (let k = 0; k < POSE_FLOATS; k++) out[POSE_FLOATS * b + k] = (k < 3 ? pStep : qStep) * start[POSE_FLOATS * b + k];
  }
  // A jump (rare): the body's position in steps is the next row of `jumps`.
  const jumpTo = (p3) => {
    const p = jumps[nextJump];
    if (!Array.isArray(p) || p.length !== 3 || !p.every(Number.isSafeInteger)) {
      throw new Error(`recording: key '${where}jumps' row ${nextJump} is not 3 integer steps`);
    }
    nextJump++;
    now[p3] = p[0]; now[p3 + 1] = p[1]; now[p3 + 2] = p[2];
  };
  let next = 0;
  for (let f = 1; f < count; f++) {
    // Each frame starts as the one before; only the bodies that moved are written.
    const base = f * row;
    out.copyWithin(base, base - row, base);
    const mask = f * maskBytes;
    for (let b = 0; b < bodies; b++) {
      if ((moved[mask + (b >> 3)] & (1 << (b & 7))) === 0) continue;
      if (next >= moves.length) throw new Error(`recording: '${where}moves' has fewer rows than bits set in 'moved'`);
      const p3 = 3 * b;
      if (moves[next] === JUMP) {
        jumpTo(p3);
      } else {
        now[p3] += moves[next]; now[p3 + 1] += moves[next + 1]; now[p3 + 2] += moves[next + 2];
      }
      const w = base + POSE_FLOATS * b;
      out[w] = pStep * now[p3]; out[w + 1] = pStep * now[p3 + 1]; out[w + 2] = pStep * now[p3 + 2];
      out[w + 3] = qStep * moves[next + 3]; out[w + 4] = qStep * moves[next + 4];
      out[w + 5] = qStep * moves[next + 5]; out[w + 6] = qStep * moves[next + 6];
      next += POSE_FLOATS;
    }
  }
  if (next !== moves.length) throw new Error(`recording: '${where}moves' has more rows than bits set in 'moved'`);
  if (nextJump !== jumps.length) throw new Error(`recording: key '${where}jumps' has ${jumps.length} rows, 'moves' marks ${nextJump}`);
  return out;
}

/** A signal column as floats: f32 as is, u8 / u16 as offset + scale * raw (default 0 and 1). */
function signalColumn(block, where) {
  const raw = decodeBlock(block, where);
  if (raw instanceof Float32Array) return raw;
  const offset = block.offset ?? 0, scale = block.scale ?? 1;
  const out = new Float32Array(raw.length);
  for (let i = 0; i < raw.length; i++) out[i] = offset + scale * raw[i];
  return out;
}

/**
 * Parses a recording (JSON text or the parsed object) into
 * {meta, model, terrain, frames, patches, signals} with typed arrays.
 */
export function parseRecording(input) {
  const j = typeof input === 'string' ? JSON.parse(input) : input;
  if (need(j, 'format', '') !== FORMAT) throw new Error(`recording: key 'format' is not '${FORMAT}'`);
  const version = need(j, 'version', '');
  if (!Number.isInteger(version) || version < OLDEST_VERSION || version > VERSION) {
    throw new Error(`recording: key 'version' value ${version} is not a supported one (${OLDEST_VERSION} to ${VERSION})`);
  }
  const model = need(j, 'model', '');
  const nbodies = need(model, 'bodies', 'model.').length;
  const f = need(j, 'frames', '');
  const count = need(f, 'count', 'frames.');
  const frames = {
    rate: need(f, 'rate', 'frames.'),
    count,
    t: decodeBlock(need(f, 't', 'frames.'), 'frames.t'),
    // Version 1: f32 only; version 2: quantised unless the writer found they did not fit.
    bodyPose: version >= 2 && !('body_pose' in f)
      ? decodeQuantisedPoses(need(f, 'body_pose_q', 'frames.'), count, nbodies)
      : decodeBlock(need(f, 'body_pose', 'frames.'), 'frames.body_pose'),
    pEst: decodeBlock(need(f, 'p_est', 'frames.'), 'frames.p_est'),
    contacts: decodeBlock(need(f, 'contacts', 'frames.'), 'frames.contacts'),
    bodies: nbodies,
  };
  if (frames.t.length !== count || frames.bodyPose.length !== count * nbodies * POSE_FLOATS ||
      frames.pEst.length !== count * 3 || frames.contacts.length !== count) {
    throw new Error(`recording: frame blocks do not hold ${count} frames of ${nbodies} bodies`);
  }
  const ter = need(j, 'terrain', '');
  const hf = need(ter, 'hfield', 'terrain.');
  const q = decodeBlock(need(hf, 'heights', 'terrain.hfield.'), 'terrain.hfield.heights');
  if (q.length !== hf.rows * hf.cols) throw new Error('recording: hfield size mismatch');
  const heights = new Float32Array(q.length);
  const { offset, scale } = hf.heights;
  for (let i = 0; i < q.length; i++) heights[i] = offset + scale * q[i];
  const terrain = { ...ter, hfield: { ...hf, heights } };

  const p = need(j, 'patches', '');
  const pd = decodeBlock(need(p, 'data', 'patches.'), 'patches.data');
  const patches = [];
  for (let i = 0; i < p.count; i++) {
    const v = pd.subarray(8 * i, 8 * i + 8);
    patches.push({ t: v[0], x: v[1], y: v[2], yaw: v[3], halfLength: v[4], halfWidth: v[5],
                   r_e: v[6], h_e: v[7] });
  }
  const s = need(j, 'signals', '');
  const signals = { count: s.count, names: s.names, columns: {} };
  for (const name of s.names) {
    signals.columns[name] = signalColumn(need(s.columns, name, 'signals.columns.'), `signals.columns.${name}`);
  }
  return {
    meta: { scenario: j.scenario, mode: j.mode, seed: j.seed, notes: j.notes ?? [], mass: j.mass,
            camera: j.camera, legs: need(j, 'legs', '') },
    model, terrain, frames, patches, signals,
  };
}

/**
 * Index of the body named 'torso' (frame B) in model.bodies, 0 if none has that name. Not
 * always 0: courses with loose stones list the stones' bodies first.
 */
export function torsoIndex(rec) {
  return Math.max(rec.model.bodies.findIndex((b) => b.name === 'torso'), 0);
}

/** Index of the last sample of sorted `times` at or before t (0 before the first). */
export function indexAt(times, t) {
  let lo = 0;
  let hi = times.length - 1;
  if (hi < 0 || t <= times[0]) return 0;
  if (t >= times[hi]) return hi;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= t) lo = mid; else hi = mid;
  }
  return lo;
}

/** Duration [s] from the first to the last frame. */
export function duration(rec) {
  const t = rec.frames.t;
  return t.length ? t[t.length - 1] - t[0] : 0;
}

/**
 * Pose of body b at time t: {p: [x,y,z], q: [w,x,y,z]}, linear in position and normalised
 * linear (nlerp, shortest arc) in orientation between the two frames around t.
 */
export function bodyPoseAt(rec, b, t) {
  const { t: times, bodyPose, bodies } = rec.frames;
  const i = indexAt(times, t);
  const j = Math.min(i + 1, times.length - 1);
  const span = times[j] - times[i];
  const a = span > 0 ? Math.min(Math.max((t - times[i]) / span, 0), 1) : 0;
  const oi = (i * bodies + b) * POSE_FLOATS;
  const oj = (j * bodies + b) * POSE_FLOATS;
  const p = [0, 1, 2].map((k) => bodyPose[oi + k] + a * (bodyPose[oj + k] - bodyPose[oi + k]));
  let dot = 0;
  for (let k = 3; k < 7; k++) dot += bodyPose[oi + k] * bodyPose[oj + k];
  const sign = dot < 0 ? -1 : 1;
  const q = [3, 4, 5, 6].map((k) => bodyPose[oi + k] + a * (sign * bodyPose[oj + k] - bodyPose[oi + k]));
  const n = Math.hypot(...q) || 1;
  return { p, q: q.map((v) => v / n) };
}

/** Rotates vector v by unit quaternion q = [w, x, y, z]. */
export function rotate(q, v) {
  const [w, x, y, z] = q;
  // v' = v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z)
  const c1 = [y * v[2] - z * v[1], z * v[0] - x * v[2], x * v[1] - y * v[0]];
  const c2 = [y * c1[2] - z * c1[1], z * c1[0] - x * c1[2], x * c1[1] - y * c1[0]];
  return [0, 1, 2].map((k) => v[k] + 2 * w * c1[k] + 2 * c2[k]);
}

/** World position of a geom (its centre) in frame i. */
export function geomPositionInFrame(rec, geom, i) {
  const { bodyPose, bodies } = rec.frames;
  const o = (i * bodies + geom.body) * POSE_FLOATS;
  const q = [bodyPose[o + 3], bodyPose[o + 4], bodyPose[o + 5], bodyPose[o + 6]];
  const r = rotate(q, geom.pos);
  return [bodyPose[o] + r[0], bodyPose[o + 1] + r[1], bodyPose[o + 2] + r[2]];
}

/**
 * Footholds: where each foot came down (contact bit rising), in time order:
 * [{t, leg, p: [x,y,z] (foot centre), r (foot radius)}]. Foot geoms are found by their name "<LEG>_foot".
 */
export function footholds(rec) {
  const legs = rec.meta.legs;
  const feet = legs.map((leg) => rec.model.geoms.find((g) => g.name === `${leg}_foot`));
  const out = [];
  const { contacts, t } = rec.frames;
  for (let i = 0; i < contacts.length; i++) {
    const prev = i > 0 ? contacts[i - 1] : 0;
    for (let l = 0; l < legs.length; l++) {
      const bit = 1 << l;
      if ((contacts[i] & bit) && !(prev & bit) && feet[l]) {
        out.push({ t: t[i], leg: legs[l], p: geomPositionInFrame(rec, feet[l], i), r: feet[l].size[0] });
      }
    }
  }
  return out;
}

/**
 * Cost of transport (23) per signal sample: power / (m g v), with v the speed averaged over
 * `window` samples so that the stride's speed ripple does not blow it up; NaN below 1 cm/s.
 */
export function costOfTransport(rec, window = 10) {
  const { power, speed } = rec.signals.columns;
  const n = rec.signals.count;
  const out = new Float32Array(n);
  const g = 9.81;
  for (let i = 0; i < n; i++) {
    let p = 0, v = 0, k = 0;
    for (let j = Math.max(0, i - window + 1); j <= i; j++, k++) { p += power[j]; v += speed[j]; }
    p /= k; v /= k;
    out[i] = v > 0.01 ? p / (rec.meta.mass * g * v) : NaN;
  }
  return out;
}

/** Segment of the course at world x (or null). */
export function segmentAt(rec, x) {
  return rec.terrain.segments.find((s) => x >= s.x_begin && x < s.x_end) ?? null;
}
