// The three.js scene of a recording: course, robot (from the recorded MuJoCo geoms), path,
// trajectories, footholds, terrain-map patches and the stereo camera's frustum. World frame W of
// the simulator: x along the course, z up.
import * as THREE from 'three';
import { mergeGeometries } from 'three/examples/jsm/utils/BufferGeometryUtils.js';
import { bodyPoseAt, footholds, torsoIndex } from './recording.js';

/** Blue (0) -> green -> yellow -> red (1) for a value in [0, 1]. */
export function heat(v) {
  const x = Math.min(Math.max(v, 0), 1);
  const c = new THREE.Color();
  c.setHSL((1 - x) * 0.66, 0.85, 0.5);
  return c;
}

const LEG_COLOURS = [0xe6194b, 0x3cb44b, 0x4363d8, 0xf58231, 0x911eb4, 0x42d4f4];

// Few materials, shared, with small shaders: with software WebGL (SwiftShader) every distinct
// shader and pipeline state is compiled at the first frame that draws it, about 0.1 s for a
// small shader and several times that for MeshLambertMaterial's per-pixel lighting; together
// they were most of the page's opening time. Everything lit (terrain, robot, waypoints, grass)
// uses one shader that lights the vertices and takes its colour from them.

// The light: a sky/ground hemisphere and a sun, both of intensity 1.6, as three.js's
// HemisphereLight and DirectionalLight with MeshLambertMaterial computed them per pixel.
const SKY = new THREE.Color(0xffffff), GROUND = new THREE.Color(0x556644), SUN = new THREE.Color(0xffffff);
const LIGHT_INTENSITY = 1.6;
const SUN_DIRECTION_W = new THREE.Vector3(-2, -3, 6).normalize();  // towards the sun

const LIT_VERTEX = `
uniform vec3 sky, ground, sun, sunDirection_W;
varying vec3 vColour;
void main() {
  // Bodies are only rotated and moved (no scale): the model matrix turns normals into W.
  vec3 n_W = normalize(mat3(modelMatrix) * normal);
  // Lambert: irradiance (hemisphere blended by the normal's z, sun by the cosine) times albedo/pi.
  vec3 irradiance = mix(ground, sky, 0.5 + 0.5 * n_W.z) + sun * max(dot(n_W, sunDirection_W), 0.0);
  vColour = color * irradiance * ${(1 / Math.PI).toFixed(6)};
  gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
}`;

const LIT_FRAGMENT = `
uniform float opacity;
varying vec3 vColour;
void main() {
  gl_FragColor = linearToOutputTexel(vec4(vColour, opacity));
}`;

/** The lit material (colours from the vertices); opacity < 1 makes it translucent. */
function litMaterial(opacity = 1) {
  const scaled = (c) => c.clone().multiplyScalar(LIGHT_INTENSITY);
  return new THREE.ShaderMaterial({
    vertexShader: LIT_VERTEX,
    fragmentShader: LIT_FRAGMENT,
    vertexColors: true,
    transparent: opacity < 1,
    depthWrite: opacity >= 1,
    uniforms: {
      sky: { value: scaled(SKY) }, ground: { value: scaled(GROUND) }, sun: { value: scaled(SUN) },
      sunDirection_W: { value: SUN_DIRECTION_W }, opacity: { value: opacity },
    },
  });
}

/** Lines of every colour in one material (colours per vertex), all drawn as segment lists. */
function lineMaterial() {
  return new THREE.LineBasicMaterial({ vertexColors: true });
}

function terrainMesh(terrain, lit) {
  const hf = terrain.hfield;
  // At most ~120k vertices: every sample on small courses, every 2nd on the testbed.
  const stride = Math.max(1, Math.ceil(Math.sqrt((hf.rows * hf.cols) / 120000)));
  const nr = Math.floor((hf.rows - 1) / stride) + 1;
  const nc = Math.floor((hf.cols - 1) / stride) + 1;
  const pos = new Float32Array(nr * nc * 3);
  const col = new Float32Array(nr * nc * 3);
  let zmin = Infinity, zmax = -Infinity;
  for (const z of hf.heights) { zmin = Math.min(zmin, z); zmax = Math.max(zmax, z); }
  const span = Math.max(zmax - zmin, 1e-3);
  const half = terrain.width / 2;
  const inside = new THREE.Color(0x8a7a5c), outside = new THREE.Color(0x5f6b55);
  for (let i = 0; i < nr; i++) {
    for (let j = 0; j < nc; j++) {
      const r = i * stride, c = j * stride;
      const x = hf.x_min + c * hf.spacing, y = hf.y_min + r * hf.spacing;
      const z = hf.heights[r * hf.cols + c];
      const k = (i * nc + j) * 3;
      pos[k] = x; pos[k + 1] = y; pos[k + 2] = z;
      const base = Math.abs(y) <= half && x >= 0 && x <= terrain.segments.at(-1).x_end ? inside : outside;
      const shade = 0.75 + 0.45 * (z - zmin) / span;
      col[k] = base.r * shade; col[k + 1] = base.g * shade; col[k + 2] = base.b * shade;
    }
  }
  const index = new Uint32Array((nr - 1) * (nc - 1) * 6);
  let n = 0;
  for (let i = 0; i + 1 < nr; i++) {
    for (let j = 0; j + 1 < nc; j++) {
      const a = i * nc + j, b = a + 1, c = a + nc, d = c + 1;
      index[n++] = a; index[n++] = b; index[n++] = d;
      index[n++] = a; index[n++] = d; index[n++] = c;
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  g.setAttribute('normal', new THREE.BufferAttribute(gridNormals(pos, nr, nc), 3));
  g.setAttribute('color', new THREE.BufferAttribute(col, 3));
  g.setIndex(new THREE.BufferAttribute(index, 1));
  const mesh = new THREE.Mesh(g, lit);
  mesh.name = 'terrain';
  return mesh;
}

/**
 * Unit normals of a regular grid of points (row-major, nr x nc, x along columns, y along
 * rows) from central differences of z (one-sided at the borders): the same surface as
 * averaging the face normals, in one pass instead of three.js's per-triangle accumulation.
 */
function gridNormals(pos, nr, nc) {
  const out = new Float32Array(pos.length);
  const at = (i, j) => 3 * (i * nc + j);
  for (let i = 0; i < nr; i++) {
    const i0 = Math.max(i - 1, 0), i1 = Math.min(i + 1, nr - 1);
    for (let j = 0; j < nc; j++) {
      const j0 = Math.max(j - 1, 0), j1 = Math.min(j + 1, nc - 1);
      const ax = at(i, j1), bx = at(i, j0), ay = at(i1, j), by = at(i0, j);
      const dzdx = (pos[ax + 2] - pos[bx + 2]) / ((pos[ax] - pos[bx]) || 1);
      const dzdy = (pos[ay + 2] - pos[by + 2]) / ((pos[ay + 1] - pos[by + 1]) || 1);
      const inv = 1 / Math.hypot(dzdx, dzdy, 1);
      const k = at(i, j);
      out[k] = -dzdx * inv; out[k + 1] = -dzdy * inv; out[k + 2] = inv;
    }
  }
  return out;
}

/** Height of the course at (x, y), nearest sample. */
export function heightAt(terrain, x, y) {
  const hf = terrain.hfield;
  const c = Math.min(Math.max(Math.round((x - hf.x_min) / hf.spacing), 0), hf.cols - 1);
  const r = Math.min(Math.max(Math.round((y - hf.y_min) / hf.spacing), 0), hf.rows - 1);
  return hf.heights[r * hf.cols + c];
}

/** Vertex colours of one colour for every vertex of g (in place); returns g. */
function paint(g, colour) {
  const n = g.attributes.position.count;
  const col = new Float32Array(3 * n);
  for (let i = 0; i < n; i++) { col[3 * i] = colour.r; col[3 * i + 1] = colour.g; col[3 * i + 2] = colour.b; }
  g.setAttribute('color', new THREE.BufferAttribute(col, 3));
  // Same vertex layout as the terrain (position, normal, colour): one pipeline for both.
  g.deleteAttribute('uv');
  return g;
}

/** Segment list (pairs of points [x,y,z]) with one colour per pair, as flat arrays. */
class SegmentList {
  constructor() { this.pos = []; this.col = []; }

  add(a, b, colour) {
    this.pos.push(...a, ...b);
    this.col.push(colour.r, colour.g, colour.b, colour.r, colour.g, colour.b);
  }

  /** Consecutive points of a polyline as segments. */
  addPolyline(points, colour) {
    for (let i = 0; i + 1 < points.length; i++) this.add(points[i], points[i + 1], colour);
  }

  /** A polyline dashed: `dash` [m] drawn, `gap` [m] left out, along its length. */
  addDashed(points, dash, gap, colour) {
    let phase = 0;  // distance into the current dash + gap period
    for (let i = 0; i + 1 < points.length; i++) {
      const [a, b] = [points[i], points[i + 1]];
      const len = Math.hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
      const at = (s) => a.map((v, k) => v + (b[k] - v) * (s / len));
      for (let s = 0; s < len;) {
        const inDash = phase < dash;
        const step = Math.min(len - s, inDash ? dash - phase : dash + gap - phase);
        if (inDash) this.add(at(s), at(s + step), colour);
        s += step;
        phase = (phase + step) % (dash + gap);
      }
    }
  }

  lines(material) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(this.pos), 3));
    g.setAttribute('color', new THREE.BufferAttribute(new Float32Array(this.col), 3));
    return new THREE.LineSegments(g, material);
  }
}

/**
 * The course's furniture: segment boundaries, the path with its waypoints, grass patches.
 * Returns {group, labels: [{text, p_W}]} (the segment names, drawn by the page over the canvas).
 */
function courseDecor(rec, lit, lineMat) {
  const group = new THREE.Group();
  const t = rec.terrain;
  const half = t.width / 2;
  const lines = new SegmentList();
  const labels = [];
  const grassMaterial = litMaterial(0.22);
  // Segment boundaries across the course, with the segment's name above its middle.
  const white = new THREE.Color(0xffffff), yellow = new THREE.Color(0xffff00);
  for (const s of t.segments) {
    const pts = [];
    for (let y = -half; y <= half + 1e-9; y += 0.05) pts.push([s.x_begin, y, heightAt(t, s.x_begin, y) + 0.01]);
    lines.addPolyline(pts, white);
    const mid = 0.5 * (s.x_begin + s.x_end);
    labels.push({ text: `${s.name} ${s.type}${s.has_grass ? '+grass' : ''}`,
                  p_W: new THREE.Vector3(mid, half + 0.15, heightAt(t, mid, 0) + 0.35) });
  }
  // Grass patches: translucent boxes of the blade height (the blades themselves are only in the
  // cameras' visual model).
  for (const g of t.grass) {
    const box = new THREE.Mesh(paint(new THREE.BoxGeometry(g.x_end - g.x_begin, t.width, g.height),
                                      new THREE.Color(0x4caf50)), grassMaterial);
    box.position.set(0.5 * (g.x_begin + g.x_end), 0, heightAt(t, 0.5 * (g.x_begin + g.x_end), 0) + g.height / 2);
    group.add(box);
  }
  // Path through the waypoints, dashed, just above the ground; a ball on each waypoint (one
  // merged mesh).
  const path = t.waypoints.map(([x, y]) => [x, y, heightAt(t, x, y) + 0.015]);
  lines.addDashed(path, 0.08, 0.05, yellow);
  group.add(lines.lines(lineMat));
  if (path.length) {
    const balls = path.map((p) => paint(new THREE.SphereGeometry(0.03, 12, 8), yellow).translate(...p));
    group.add(new THREE.Mesh(mergeGeometries(balls), lit));
  }
  return { group, labels };
}

/** Line through the frames' points getter(i) = [x,y,z], drawn up to the cursor by update(). */
function trajectory(rec, getter, colour, lineMat) {
  const lines = new SegmentList();
  const c = new THREE.Color(colour);
  for (let i = 0; i + 1 < rec.frames.count; i++) lines.add(getter(i), getter(i + 1), c);
  return lines.lines(lineMat);
}

function geomMesh(geom, lit) {
  const [a, b, c] = geom.size;
  let g;
  switch (geom.type) {
    case 'box': g = new THREE.BoxGeometry(2 * a, 2 * b, 2 * c); break;
    case 'sphere': g = new THREE.SphereGeometry(a, 16, 12); break;
    case 'ellipsoid': g = new THREE.SphereGeometry(1, 16, 12); g.scale(a, b, c); break;
    // MuJoCo capsules and cylinders lie along z of the geom, three.js builds them along y.
    case 'capsule': g = new THREE.CapsuleGeometry(a, 2 * b, 4, 12); g.rotateX(Math.PI / 2); break;
    case 'cylinder': g = new THREE.CylinderGeometry(a, a, 2 * b, 16); g.rotateX(Math.PI / 2); break;
    default: return null;
  }
  const [r, gr, bl, alpha] = geom.rgba;
  // MuJoCo's rgba taken as linear values (three.js's working colour space).
  const m = new THREE.Mesh(paint(g, new THREE.Color(r, gr, bl)), alpha < 1 ? litMaterial(alpha) : lit);
  m.position.set(...geom.pos);
  m.quaternion.set(geom.quat[1], geom.quat[2], geom.quat[3], geom.quat[0]);
  m.name = geom.name;
  return m;
}

function frustum(rec, cam, lineMat) {
  const depth = Math.min(rec.meta.camera.far, 1.0);
  const fovy = (cam.fovy_deg * Math.PI) / 180;
  const hy = depth * Math.tan(fovy / 2);
  const hx = hy * rec.meta.camera.width / rec.meta.camera.height;
  // MuJoCo camera frame: looks along -z, y up.
  const c = [[-hx, -hy, -depth], [hx, -hy, -depth], [hx, hy, -depth], [-hx, hy, -depth]];
  const lines = new SegmentList();
  const cyan = new THREE.Color(0x00e5ff);
  for (let i = 0; i < 4; i++) { lines.add([0, 0, 0], c[i], cyan); lines.add(c[i], c[(i + 1) % 4], cyan); }
  const obj = lines.lines(lineMat);
  obj.position.set(...cam.pos);
  obj.quaternion.set(cam.quat[1], cam.quat[2], cam.quat[3], cam.quat[0]);
  obj.name = `frustum_${cam.name}`;
  return obj;
}

/**
 * The materials the first frame draws with, shared by every object of their kind: lit (terrain,
 * robot, waypoints), lines, footholds (markers drawn over the ground).
 */
export function createMaterials() {
  return {
    lit: litMaterial(),
    lines: lineMaterial(),
    // Markers: drawn over the (down-sampled) terrain mesh, which may cover the contact point.
    footholds: new THREE.MeshBasicMaterial({ color: 0xffffff, depthTest: false }),
  };
}

/**
 * Draws a small object with each of `materials` into one pixel and flushes without waiting, so
 * that software WebGL compiles their shaders and pipelines (in the GPU process, on another
 * core) while the page reads the recording and builds the scene. The first frame clears it.
 */
export function warmUp(renderer, materials) {
  const scene = new THREE.Scene();
  const white = new THREE.Color(1, 1, 1);
  // The same vertex layouts as the scene's objects: a pipeline is compiled per layout too.
  scene.add(new THREE.Mesh(paint(new THREE.BoxGeometry(1, 1, 1), white), materials.lit));
  const segment = new SegmentList();
  segment.add([0, 0, 0], [1, 0, 0], white);
  scene.add(segment.lines(materials.lines));
  const marker = new THREE.InstancedMesh(new THREE.CircleGeometry(1, 8), materials.footholds, 1);
  marker.setMatrixAt(0, new THREE.Matrix4());
  marker.setColorAt(0, white);
  marker.frustumCulled = false;
  scene.add(marker);
  const camera = new THREE.PerspectiveCamera(50, 1, 0.1, 10);
  camera.position.set(0.5, 0.5, 3);
  renderer.setScissorTest(true);
  renderer.setScissor(0, 0, 1, 1);
  renderer.render(scene, camera);
  renderer.setScissorTest(false);
  renderer.getContext().flush();
  scene.traverse((o) => o.geometry?.dispose());
}

/** Builds the scene with `materials` (createMaterials()); returns {scene, update(t, overlay), torso, labels, ...}. */
export function buildScene(rec, materials = createMaterials()) {
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xbfd4e6);
  const { lit, lines: lineMat } = materials;
  scene.add(terrainMesh(rec.terrain, lit));
  const decor = courseDecor(rec, lit, lineMat);
  scene.add(decor.group);

  // Robot: one group per recorded body, its geoms inside at their recorded local poses.
  const bodies = rec.model.bodies.map((b) => { const o = new THREE.Group(); o.name = b.name; scene.add(o); return o; });
  for (const g of rec.model.geoms) {
    const m = geomMesh(g, lit);
    if (m) bodies[g.body].add(m);
  }
  const left = rec.model.cameras.find((c) => c.name.includes('left')) ?? rec.model.cameras[0];
  if (left) bodies[left.body].add(frustum(rec, left, lineMat));

  // Ground truth (green) and the estimate navigation used (orange), drawn up to the cursor.
  const bp = rec.frames.bodyPose, nb = rec.frames.bodies, pe = rec.frames.pEst;
  const torso = torsoIndex(rec);
  const at = (i) => (i * nb + torso) * 7;
  const truth = trajectory(rec, (i) => [bp[at(i)], bp[at(i) + 1], bp[at(i) + 2]], 0x00c853, lineMat);
  const est = trajectory(rec, (i) => [pe[3 * i], pe[3 * i + 1], pe[3 * i + 2]], 0xff6d00, lineMat);
  scene.add(truth, est);

  // Footholds: a disc per touchdown, coloured per leg.
  const holds = footholds(rec);
  const disc = new THREE.CircleGeometry(0.03, 16);
  const holdMesh = new THREE.InstancedMesh(disc, materials.footholds, Math.max(holds.length, 1));
  holdMesh.renderOrder = 10;
  // The instance count grows with time: a bounding sphere computed early would cull them.
  holdMesh.frustumCulled = false;
  const mtx = new THREE.Matrix4();
  holds.forEach((h, i) => {
    // At the contact point (the foot sphere's bottom), a little above the ground.
    mtx.makeTranslation(h.p[0], h.p[1], h.p[2] - h.r + 0.004);
    holdMesh.setMatrixAt(i, mtx);
    holdMesh.setColorAt(i, new THREE.Color(LEG_COLOURS[rec.meta.legs.indexOf(h.leg) % 6]));
  });
  holdMesh.count = 0;
  holdMesh.name = 'footholds';
  scene.add(holdMesh);

  // Terrain map: each stereo patch as it entered the map, coloured by r_e or h_e.
  const patches = rec.patches;
  const patchMesh = new THREE.InstancedMesh(new THREE.PlaneGeometry(1, 1),
    new THREE.MeshBasicMaterial({ color: 0xffffff, transparent: true, opacity: 0.45, depthWrite: false,
                                  polygonOffset: true, polygonOffsetFactor: -4, side: THREE.DoubleSide }),
    Math.max(patches.length, 1));
  const q = new THREE.Quaternion(), s = new THREE.Vector3(), p = new THREE.Vector3();
  const zAxis = new THREE.Vector3(0, 0, 1);
  patches.forEach((pa, i) => {
    q.setFromAxisAngle(zAxis, pa.yaw);
    s.set(2 * pa.halfLength, 2 * pa.halfWidth, 1);
    // Above the highest ground under the patch (flat patches on bumpy ground would vanish).
    let top = -Infinity;
    for (const [u, v] of [[0, 0], [1, 1], [1, -1], [-1, 1], [-1, -1], [0.5, 0], [-0.5, 0]]) {
      const dx = u * pa.halfLength, dy = v * pa.halfWidth;
      top = Math.max(top, heightAt(rec.terrain, pa.x + dx * Math.cos(pa.yaw) - dy * Math.sin(pa.yaw),
                                   pa.y + dx * Math.sin(pa.yaw) + dy * Math.cos(pa.yaw)));
    }
    p.set(pa.x, pa.y, top + 0.01);
    patchMesh.setMatrixAt(i, mtx.compose(p, q, s));
  });
  patchMesh.count = 0;
  patchMesh.frustumCulled = false;
  patchMesh.name = 'terrain_map';
  scene.add(patchMesh);
  let overlayShown = '';

  function setOverlay(kind) {
    if (kind === overlayShown) return;
    overlayShown = kind;
    patches.forEach((pa, i) => patchMesh.setColorAt(i, heat(kind === 'h_e' ? pa.h_e : pa.r_e)));
    if (patchMesh.instanceColor) patchMesh.instanceColor.needsUpdate = true;
  }
  setOverlay('r_e');

  const vq = new THREE.Quaternion();
  // Objects with nothing to draw yet are hidden rather than drawn empty: an empty draw still
  // costs its shader's compilation, which software WebGL would pay before the first frame.
  function update(t, overlay) {
    for (let b = 0; b < bodies.length; b++) {
      const pose = bodyPoseAt(rec, b, t);
      bodies[b].position.set(...pose.p);
      vq.set(pose.q[1], pose.q[2], pose.q[3], pose.q[0]);
      bodies[b].quaternion.copy(vq);
    }
    const times = rec.frames.t;
    let shown = 0;
    while (shown < times.length && times[shown] <= t) shown++;
    for (const line of [truth, est]) {
      line.geometry.setDrawRange(0, 2 * Math.max(shown - 1, 0));
      line.visible = shown > 1;
    }
    let h = 0;
    while (h < holds.length && holds[h].t <= t) h++;
    holdMesh.count = h;
    holdMesh.visible = h > 0;
    let k = 0;
    while (k < patches.length && patches[k].t <= t) k++;
    patchMesh.visible = overlay !== 'none' && k > 0;
    if (overlay !== 'none') setOverlay(overlay);
    patchMesh.count = k;
  }

  return { scene, update, torso: bodies[torso], bodies, footholds: holds, patchMesh, holdMesh,
           labels: decor.labels };
}
