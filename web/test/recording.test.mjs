// Unit tests of the recording reader (node --test). A synthetic recording is encoded here the
// way docs/recording.md describes, in version 1 (f32) and version 2 (quantised poses, integer
// signals); tests/data/recording_v1.json is a version-1 file of the C++ writer; when
// WEAVER_RECORDING names a file written by `weaver run`, the same checks of structure run on it
// too (the C++ writer and the JS reader agree).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import {
  parseRecording, decodeBlock, indexAt, bodyPoseAt, rotate, footholds, costOfTransport,
  segmentAt, duration, torsoIndex, POSE_FLOATS, VERSION,
} from '../src/recording.js';

// Quantised poses: half a step of 0.05 mm, plus float32 rounding of the value read back.
const P_STEP = 5e-5, Q_STEP = 1 / 32767;
const POSITION_TOL = P_STEP / 2 + 1e-6;
const QUAT_TOL = Q_STEP / 2 + 1e-7;

const block = (Type, dtype, values, shape) => ({
  dtype, shape, b64: Buffer.from(new Type(values).buffer).toString('base64'),
});

/** Two bodies (torso, leg with a foot 0.1 m below it), 3 frames at 10 Hz. */
function synthetic() {
  const poses = [];
  for (let i = 0; i < 3; i++) {
    // torso walks +x by 0.1 m a frame; yaw 0, then 90 deg about z in the last frame
    const q = i < 2 ? [1, 0, 0, 0] : [Math.SQRT1_2, 0, 0, Math.SQRT1_2];
    poses.push(0.1 * i, 0, 0.3, ...q);
    poses.push(0.1 * i + 0.2, 0.1, 0.2, ...q);
  }
  return {
    format: 'weaver-recording', version: 1, scenario: 'unit', mode: 'combined', seed: 1,
    notes: ['approx'], mass: 10, camera: { width: 320, height: 240, far: 5 },
    legs: ['LF', 'LM', 'LR', 'RR', 'RM', 'RF'],
    model: {
      nq: 8,
      bodies: [{ name: 'torso', parent: -1 }, { name: 'LF_tarsus', parent: 0 }],
      geoms: [{ name: 'LF_foot', body: 1, type: 'sphere', size: [0.02, 0, 0], pos: [0.1, 0, 0],
                quat: [1, 0, 0, 0], rgba: [1, 1, 1, 1] }],
      cameras: [],
    },
    terrain: {
      name: 'unit', width: 0.9, seed: 1,
      hfield: { rows: 2, cols: 3, x_min: -1, y_min: -1, spacing: 0.5,
                heights: { ...block(Uint16Array, 'u16', [0, 65535, 0, 1, 2, 3], [2, 3]),
                           offset: -0.1, scale: 0.2 / 65535 } },
      segments: [{ name: 'A', type: 'flat', x_begin: 0, x_end: 1 },
                 { name: 'B', type: 'rough', x_begin: 1, x_end: 2 }],
      grass: [], waypoints: [[0, 0], [2, 0]],
    },
    frames: {
      rate: 10, count: 3,
      t: block(Float32Array, 'f32', [0, 0.1, 0.2], [3]),
      body_pose: block(Float32Array, 'f32', poses, [3, 2, 7]),
      p_est: block(Float32Array, 'f32', [0, 0, 0.3, 0.1, 0, 0.3, 0.21, 0, 0.3], [3, 3]),
      contacts: block(Uint8Array, 'u8', [0, 1, 1], [3]),
    },
    patches: { count: 1, fields: [], data: block(Float32Array, 'f32', [0.1, 1, 0, 0, 0.3, 0.2, 0.5, 0.25], [1, 8]) },
    signals: { count: 3, names: ['t', 'power', 'speed'], columns: {
      t: block(Float32Array, 'f32', [0, 0.1, 0.2], [3]),
      power: block(Float32Array, 'f32', [98.1, 98.1, 98.1], [3]),
      speed: block(Float32Array, 'f32', [0.005, 0.1, 0.1], [3]),
    } },
  };
}

/**
 * The synthetic recording in version 2, encoded here from docs/recording.md (not by the C++
 * writer): poses as body_pose_q, the constant power column as u8 zeros above its value.
 */
function syntheticV2() {
  const r = synthetic();
  r.version = 2;
  const bodies = 2, count = 3;
  const poses = decodeBlock(r.frames.body_pose, 'poses');
  const steps = Array.from(poses, (v, i) => Math.round(v / (i % POSE_FLOATS < 3 ? P_STEP : Q_STEP)));
  const moved = [0], moves = [];
  for (let f = 1; f < count; f++) {
    let bits = 0;
    for (let b = 0; b < bodies; b++) {
      const now = (f * bodies + b) * POSE_FLOATS, before = now - bodies * POSE_FLOATS;
      if (steps.slice(now, now + POSE_FLOATS).every((v, k) => v === steps[before + k])) continue;
      bits |= 1 << b;
      moves.push(...[0, 1, 2].map((k) => steps[now + k] - steps[before + k]), ...steps.slice(now + 3, now + 7));
    }
    moved.push(bits);
  }
  delete r.frames.body_pose;
  r.frames.body_pose_q = {
    p_step: P_STEP, q_step: Q_STEP,
    start: block(Int32Array, 'i32', steps.slice(0, bodies * POSE_FLOATS), [bodies, POSE_FLOATS]),
    moved: block(Uint8Array, 'u8', moved, [count, 1]),
    moves: block(Int16Array, 'i16', moves, [moves.length / POSE_FLOATS, POSE_FLOATS]),
    jumps: [],
  };
  r.signals.columns.power = { ...block(Uint8Array, 'u8', [0, 0, 0], [3]), offset: Math.fround(98.1) };
  return r;
}

test('version 2: quantised poses within half a step of version 1, integer signals as floats', () => {
  assert.equal(VERSION, 2);
  const v1 = parseRecording(synthetic());
  const v2 = parseRecording(JSON.stringify(syntheticV2()));
  assert.ok(v2.frames.bodyPose instanceof Float32Array);
  assert.equal(v2.frames.bodyPose.length, v1.frames.bodyPose.length);
  v1.frames.bodyPose.forEach((want, i) => {
    const tol = i % POSE_FLOATS < 3 ? POSITION_TOL : QUAT_TOL;
    assert.ok(Math.abs(v2.frames.bodyPose[i] - want) <= tol, `value ${i}: ${v2.frames.bodyPose[i]} vs ${want}`);
  });
  assert.ok(v2.signals.columns.power instanceof Float32Array);
  assert.deepEqual(Array.from(v2.signals.columns.power), Array.from(v1.signals.columns.power));
  assert.equal(footholds(v2).length, 1);
});

test('version 2: a move past int16 is a jump to the position in steps', () => {
  // The leg (body 1) falls 2 km in frame 2: its row of moves says JUMP, jumps has its steps.
  const r = syntheticV2();
  const q = r.frames.body_pose_q;
  const moves = Array.from(decodeBlock(q.moves, 'moves'));
  const fallen = [Math.round(0.4 / P_STEP), Math.round(0.1 / P_STEP), Math.round(-2000 / P_STEP)];
  moves.splice(3 * POSE_FLOATS, 3, -32768, 0, 0);
  q.moves = block(Int16Array, 'i16', moves, [4, POSE_FLOATS]);
  q.jumps = [fallen];
  const poses = parseRecording(r).frames.bodyPose;
  const o = (2 * 2 + 1) * POSE_FLOATS;
  assert.deepEqual(Array.from(poses.subarray(o, o + 3)), fallen.map((p) => Math.fround(p * P_STEP)));
  q.jumps = [];
  assert.throws(() => parseRecording(r), /'frames\.body_pose_q\.jumps' row 0 is not 3 integer steps/);
  q.jumps = [fallen, fallen];
  assert.throws(() => parseRecording(r), /jumps' has 2 rows, 'moves' marks 1/);
});

test('version 2: quantised blocks that disagree are rejected', () => {
  // Both bodies move in frames 1 and 2: four rows of moves, one left out.
  const fewer = syntheticV2();
  const moves = decodeBlock(fewer.frames.body_pose_q.moves, 'moves');
  assert.equal(moves.length, 4 * POSE_FLOATS);
  fewer.frames.body_pose_q.moves = block(Int16Array, 'i16', Array.from(moves.subarray(0, 21)), [3, 7]);
  assert.throws(() => parseRecording(fewer), /'frames\.body_pose_q\.moves' has fewer rows than bits set/);
  const more = syntheticV2();
  more.frames.body_pose_q.moved = block(Uint8Array, 'u8', [0, 1, 0], [3, 1]);
  assert.throws(() => parseRecording(more), /has more rows than bits set/);
  const steps = syntheticV2();
  steps.frames.body_pose_q.p_step = 0;
  assert.throws(() => parseRecording(steps), /bad steps/);
  // A version-2 file may still carry f32 poses (the writer's fallback).
  const f32 = synthetic();
  f32.version = 2;
  assert.equal(parseRecording(f32).frames.bodyPose[7], Math.fround(0.2));
});

test('reads the version-1 file of the C++ writer', () => {
  const r = parseRecording(readFileSync(new URL('../../tests/data/recording_v1.json', import.meta.url), 'utf8'));
  assert.equal(r.frames.count, 5);
  assert.equal(r.frames.bodies, 2);
  // As recording_test.cc ReadsVersion1 wrote them (float arithmetic).
  for (let k = 0; k < 5; k++) {
    const a = Math.fround(0.1 * k);
    const o = k * 2 * POSE_FLOATS;
    assert.equal(r.frames.bodyPose[o], Math.fround(0.5 + Math.fround(Math.fround(0.01) * k)));
    assert.ok(Math.abs(r.frames.bodyPose[o + 3] - Math.cos(a)) < 1e-7);
    assert.ok(Math.abs(r.frames.bodyPose[o + 6] - Math.sin(a)) < 1e-7);
    assert.equal(r.frames.bodyPose[o + 7], Math.fround(0.6));
  }
  assert.equal(r.signals.columns.c_virt[1], 2500.5);
  assert.ok(Number.isNaN(r.signals.columns.r_e[1]));
  assert.equal(r.model.geoms[0].name, 'LF_foot');
});

test('decodes every block with its dtype', () => {
  const r = parseRecording(JSON.stringify(synthetic()));
  assert.equal(r.frames.count, 3);
  assert.ok(r.frames.t instanceof Float32Array);
  assert.ok(r.frames.contacts instanceof Uint8Array);
  assert.equal(r.frames.bodyPose.length, 3 * 2 * POSE_FLOATS);
  assert.equal(r.patches.length, 1);
  assert.equal(r.patches[0].h_e, 0.25);
  assert.ok(Math.abs(r.patches[0].halfWidth - 0.2) < 1e-7);
  assert.equal(r.meta.mass, 10);
  assert.deepEqual(r.meta.legs.slice(0, 2), ['LF', 'LM']);
});

test('hfield heights are offset + scale * step', () => {
  const h = parseRecording(synthetic()).terrain.hfield.heights;
  assert.ok(Math.abs(h[0] - -0.1) < 1e-7);
  assert.ok(Math.abs(h[1] - 0.1) < 1e-7);
  assert.ok(Math.abs(h[5] - (-0.1 + 3 * 0.2 / 65535)) < 1e-7);
});

test('bad input names the key or block', () => {
  const noFrames = synthetic();
  delete noFrames.frames.p_est;
  assert.throws(() => parseRecording(noFrames), /'frames\.p_est'/);
  const version = synthetic();
  version.version = 3;
  assert.throws(() => parseRecording(version), /'version' value 3 is not a supported one \(1 to 2\)/);
  version.version = 0;
  assert.throws(() => parseRecording(version), /'version' value 0/);
  const shape = synthetic();
  shape.frames.t.shape = [4];
  assert.throws(() => parseRecording(shape), /block 'frames\.t' holds 3 values, shape says 4/);
  assert.throws(() => decodeBlock({ dtype: 'f64', shape: [0], b64: '' }, 'x'), /unknown dtype 'f64'/);
});

test('indexAt finds the sample at or before t', () => {
  const t = new Float32Array([0, 0.1, 0.2, 0.3]);
  assert.equal(indexAt(t, -1), 0);
  assert.equal(indexAt(t, 0.05), 0);
  assert.equal(indexAt(t, Math.fround(0.1)), 1);  // the float32 sample itself
  assert.equal(indexAt(t, 0.25), 2);
  assert.equal(indexAt(t, 9), 3);
});

test('body poses interpolate between frames', () => {
  const r = parseRecording(synthetic());
  const mid = bodyPoseAt(r, 0, 0.05);
  assert.ok(Math.abs(mid.p[0] - 0.05) < 1e-6);
  assert.deepEqual(mid.q, [1, 0, 0, 0]);
  // Half way to a 90 deg yaw is 45 deg.
  const turn = bodyPoseAt(r, 0, 0.15);
  const yaw = 2 * Math.atan2(turn.q[3], turn.q[0]);
  assert.ok(Math.abs(yaw - Math.PI / 4) < 1e-6, `yaw ${yaw}`);
  assert.ok(Math.abs(duration(r) - 0.2) < 1e-6);
});

test('rotate turns x into y for 90 deg about z', () => {
  const v = rotate([Math.SQRT1_2, 0, 0, Math.SQRT1_2], [1, 0, 0]);
  assert.ok(Math.abs(v[0]) < 1e-12 && Math.abs(v[1] - 1) < 1e-12 && Math.abs(v[2]) < 1e-12);
});

test('footholds are where a contact bit rises, at the foot geom', () => {
  const f = footholds(parseRecording(synthetic()));
  assert.equal(f.length, 1);
  assert.equal(f[0].leg, 'LF');
  assert.ok(Math.abs(f[0].t - 0.1) < 1e-7);
  // body 1 at (0.3, 0.1, 0.2) in frame 1, foot 0.1 m along its x
  assert.ok(Math.abs(f[0].p[0] - 0.4) < 1e-6 && Math.abs(f[0].p[1] - 0.1) < 1e-6);
});

test('cost of transport is P / (m g v), NaN when standing', () => {
  const cot = costOfTransport(parseRecording(synthetic()), 1);
  assert.ok(Number.isNaN(cot[0]));
  assert.ok(Math.abs(cot[1] - 98.1 / (10 * 9.81 * 0.1)) < 1e-4);
});

test('segmentAt uses half-open intervals', () => {
  const r = parseRecording(synthetic());
  assert.equal(segmentAt(r, 0).name, 'A');
  assert.equal(segmentAt(r, 1).name, 'B');
  assert.equal(segmentAt(r, 2), null);
});

test('torsoIndex finds the torso behind the stones, 0 without one', () => {
  const bodies = (...names) => ({ model: { bodies: names.map((name) => ({ name, parent: -1 })) } });
  assert.equal(torsoIndex(bodies('stone_0', 'stone_1', 'torso', 'LF_coxa')), 2);
  assert.equal(torsoIndex(bodies('torso', 'LF_coxa')), 0);
  assert.equal(torsoIndex(bodies('base')), 0);
});

test('a recording written by weaver run parses', { skip: !process.env.WEAVER_RECORDING }, () => {
  const r = parseRecording(readFileSync(process.env.WEAVER_RECORDING, 'utf8'));
  assert.ok(r.frames.count > 10);
  assert.equal(r.model.bodies[torsoIndex(r)].name, 'torso');
  assert.equal(r.model.geoms.filter((g) => g.name.endsWith('_foot')).length, 6);
  assert.ok(r.signals.names.includes('c_virt'));
  // Frames at the recording rate, torso above the ground.
  const dt = r.frames.t[1] - r.frames.t[0];
  assert.ok(Math.abs(dt - 1 / r.frames.rate) < 0.02, `dt ${dt}`);
  assert.ok(bodyPoseAt(r, torsoIndex(r), r.frames.t[5]).p[2] > 0.05);
  assert.ok(footholds(r).length > 0);
});

test('the C++ writer quantises the poses the JS reader reads', { skip: !process.env.WEAVER_RECORDING }, () => {
  const j = JSON.parse(readFileSync(process.env.WEAVER_RECORDING, 'utf8'));
  assert.equal(j.version, VERSION);
  assert.ok('body_pose_q' in j.frames, 'no quantised poses');
  const r = parseRecording(j);
  // With ground-truth odometry p_est (stored f32) is the torso's position: the quantised torso
  // pose is within half a step of it.
  if (!r.meta.notes.some((n) => n.includes('ground-truth body pose'))) return;
  const { bodyPose, pEst, bodies, count } = r.frames;
  const torso = torsoIndex(r);
  let worst = 0;
  for (let i = 0; i < count; i++) {
    for (let k = 0; k < 3; k++) worst = Math.max(worst, Math.abs(bodyPose[(i * bodies + torso) * POSE_FLOATS + k] - pEst[3 * i + k]));
  }
  assert.ok(worst <= POSITION_TOL, `torso vs p_est: ${worst} m`);
  assert.ok(worst > 0, 'positions not quantised?');
});
