// The viewer page: loads the recording embedded in the page (or, live, from the server that
// runs the simulation), builds the scene and the plots, and runs play / pause / speed / scrub /
// follow. `window.weaverViewer` exposes the state for the browser tests.
//
// Start-up order, for a fast first frame under software WebGL (docs/recording.md, "Opening
// time"): the WebGL context and shader compilation first (the bundle precedes the recording in
// the page), then decode, build the scene, draw one frame and wait for its pixels; only then
// the plots (below the 3D view) and the animation loop.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { parseRecording, duration, segmentAt, indexAt } from './recording.js';
import { buildScene, createMaterials, warmUp } from './scene.js';
import { PlotPanel, panelsOf, segmentEntryTimes } from './plots.js';
import { LabelLayer } from './labels.js';
import { appendChunk } from './live.js';

const $ = (id) => document.getElementById(id);

// Marks of the page's start in ms since navigation start (performance.now()), kept here for the
// tests and web/scripts/measure.mjs and as performance marks 'weaver:NAME' for DevTools:
// script (the bundle runs), renderer (WebGL context, shaders started), parsed (the HTML parser
// has read the page), decoded (recording parsed), scene (built),
// first_frame (the first frame's pixels are complete: robot and course drawn), plots (drawn; the
// page is ready).
const timings = {};
function mark(name) {
  performance.mark(`weaver:${name}`);
  timings[name] = Math.round(performance.now());
}

/**
 * Whether WebGL runs on the CPU (SwiftShader, llvmpipe: headless Chromium, machines without a
 * GPU). Only a context can tell, so a throwaway one on a detached canvas is asked and dropped.
 */
function softwareWebgl() {
  const gl = document.createElement('canvas').getContext('webgl2');
  if (!gl) return true;
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  const name = String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
  gl.getExtension('WEBGL_lose_context')?.loseContext();
  return /swiftshader|llvmpipe|softpipe|software/i.test(name);
}

function createRenderer(canvas) {
  // Multisampling multiplies the fragment work, which a software rasteriser does on the CPU:
  // it made every frame about twice as slow there. With a GPU it is nearly free: keep it.
  const software = softwareWebgl();
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: !software, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  return { renderer, software };
}

/**
 * Blocks until the frame drawn so far has its pixels. Chromium's WebGL finish() only flushes
 * the commands; reading one pixel back waits for them (SwiftShader compiles its shaders there).
 */
function waitForPixels(renderer) {
  const gl = renderer.getContext();
  gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
}

/** Runs f once the frame now being prepared has gone to the screen (the next task after it). */
function afterNextPaint(f) {
  requestAnimationFrame(() => setTimeout(f, 0));
}

/** Resolves once the HTML parser has read the whole page (the recording is below the bundle). */
function documentParsed() {
  if (document.readyState !== 'loading') return Promise.resolve();
  return new Promise((resolve) => document.addEventListener('DOMContentLoaded', resolve, { once: true }));
}

function start(rec, live, gfx) {
  const canvas = $('scene');
  const { renderer, software, materials } = gfx;
  let built = buildScene(rec, materials);
  let labels = new LabelLayer($('labels'), built.labels);
  mark('scene');
  const camera = new THREE.PerspectiveCamera(50, 1, 0.02, 60);
  camera.up.set(0, 0, 1);
  const controls = new OrbitControls(camera, canvas);
  const p0 = built.torso.position;

  // A replay starts at the beginning; the live page at the newest frame, and follows it.
  let t = rec.frames.count ? rec.frames.t[live ? rec.frames.count - 1 : 0] : 0;
  let playing = !live;
  let speed = 1;
  let follow = true;
  let overlay = 'r_e';
  built.update(t, overlay);
  camera.position.set(p0.x - 1.2, p0.y - 1.6, p0.z + 1.0);
  controls.target.copy(p0);
  controls.update();

  const slider = $('time');
  const t0 = () => (rec.frames.count ? rec.frames.t[0] : 0);
  const t1 = () => t0() + duration(rec);
  const syncSlider = () => { slider.max = String(t1()); slider.min = String(t0()); slider.value = String(t); };
  syncSlider();

  let panels = [];
  function buildPlots() {
    const host = $('plots');
    host.innerHTML = '';
    const entries = segmentEntryTimes(rec);
    const width = Math.max(host.clientWidth, 600);
    panels = panelsOf(rec).map((p) => {
      const c = document.createElement('canvas');
      c.width = width; c.height = 130;
      c.className = 'plot';
      host.appendChild(c);
      return new PlotPanel(c, rec, p, entries);
    });
    for (const panel of panels) panel.draw(t);
  }

  function resize() {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== w || canvas.height !== h) {
      renderer.setSize(w, h, false);
      camera.aspect = w / Math.max(h, 1);
      camera.updateProjectionMatrix();
    }
  }

  // Frames are drawn when something changed (time, camera, overlay, size), not on every
  // animation frame: a software renderer would otherwise keep a core busy while paused.
  let dirty = true;
  controls.addEventListener('change', () => { dirty = true; });
  const last = new THREE.Vector3().copy(p0);
  function render() {
    resize();
    built.update(t, overlay);
    const p = built.torso.position;
    if (follow) {
      // Keep the camera's offset from the body: the view travels with the robot.
      camera.position.add(new THREE.Vector3().subVectors(p, last));
      controls.target.copy(p);
    }
    last.copy(p);
    controls.update();
    renderer.render(built.scene, camera);
    labels.update(camera, canvas.width, canvas.height);
    for (const panel of panels) panel.draw(t);
    const seg = segmentAt(rec, p.x);
    $('clock').textContent = `t = ${t.toFixed(2)} / ${t1().toFixed(2)} s   x = ${p.x.toFixed(2)} m   segment ${seg ? seg.name : '-'}`;
    dirty = false;
  }

  function setTime(v) {
    t = Math.min(Math.max(v, t0()), t1());
    slider.value = String(t);
    render();
  }

  slider.addEventListener('input', () => setTime(parseFloat(slider.value)));
  $('play').addEventListener('click', () => {
    playing = !playing;
    if (playing && t >= t1()) t = t0();
    $('play').textContent = playing ? 'pause' : 'play';
  });
  $('play').textContent = playing ? 'pause' : 'play';
  $('speed').addEventListener('change', () => { speed = parseFloat($('speed').value); });
  $('follow').addEventListener('change', () => { follow = $('follow').checked; dirty = true; });
  $('overlay').addEventListener('change', () => { overlay = $('overlay').value; render(); });
  window.addEventListener('resize', () => { dirty = true; });

  let wall = performance.now();
  function tick(now) {
    const dt = (now - wall) / 1000;
    wall = now;
    if (playing) {
      t += dt * speed;
      if (t >= t1()) { t = t1(); if (!live) { playing = false; $('play').textContent = 'play'; } }
      slider.value = String(t);
      dirty = true;
    }
    if (dirty) render();
    requestAnimationFrame(tick);
  }

  $('title').textContent = `${rec.meta.scenario} · ${rec.meta.mode} · seed ${rec.meta.seed}${live ? ' · LIVE' : ''}`;
  $('notes').textContent = [
    ...rec.meta.notes,
    'terrain map overlay: each stereo patch as it entered the map (the map itself blends overlapping patches)',
    'camera frustum drawn to 1 m',
  ].join(' · ');

  render();
  waitForPixels(renderer);
  mark('first_frame');
  window.weaverViewer = {
    timings,
    softwareWebgl: software,
    ready: false,
    recording: rec,
    time: () => t,
    duration: () => t1() - t0(),
    setTime,
    pause: () => { playing = false; $('play').textContent = 'play'; },
    torsoPosition: () => built.torso.position.toArray(),
    footholdsShown: () => built.holdMesh.count,
    patchesShown: () => built.patchMesh.count,
    frameIndex: () => indexAt(rec.frames.t, t),
    plotCount: () => panels.length,
  };

  // The plots are below the 3D view: drawn once the first frame is on the screen.
  afterNextPaint(() => {
    buildPlots();
    mark('plots');
    window.weaverViewer.ready = true;
    wall = performance.now();
    requestAnimationFrame(tick);
  });

  if (live) {
    // Live: fetch what the simulation added since the last poll; rebuild the static parts
    // (trajectories, footholds, plots) at most once a second.
    let rebuilt = performance.now();
    const poll = async () => {
      try {
        const r = await fetch(`/frames?from=${rec.frames.count}&patches=${rec.patches.length}&signals=${rec.signals.count}`);
        const chunk = await r.json();
        const atEnd = t >= t1() - 1e-6;
        if (appendChunk(rec, chunk) && performance.now() - rebuilt > 1000) {
          rebuilt = performance.now();
          built.scene.traverse((o) => o.geometry?.dispose?.());
          built = buildScene(rec, materials);
          labels = new LabelLayer($('labels'), built.labels);
          buildPlots();
        }
        if (atEnd) t = t1();
        dirty = true;
        syncSlider();
        $('title').textContent = `${rec.meta.scenario} · ${rec.meta.mode} · seed ${rec.meta.seed} · ${chunk.done ? 'run finished' : 'LIVE'}`;
        if (!chunk.done) setTimeout(poll, 250);
      } catch (e) {
        $('title').textContent += ' · connection lost';
      }
    };
    poll();
  }
}

async function main() {
  mark('script');
  // The bundle comes before the recording in the page: the WebGL context and the shaders are
  // started while the parser still reads the recording.
  const gfx = createRenderer($('scene'));
  gfx.materials = createMaterials();
  warmUp(gfx.renderer, gfx.materials);
  mark('renderer');
  await documentParsed();
  mark('parsed');
  // The page `weaver view` writes embeds the recording; the live page's slot stays empty.
  const embedded = document.getElementById('recording')?.textContent ?? '';
  try {
    if (/\S/.test(embedded.slice(0, 64))) {
      const rec = parseRecording(embedded);
      mark('decoded');
      start(rec, false, gfx);
    } else {
      // Live: a page opened before the run's first frame waits for one (an empty recording has
      // no time axis to start from).
      let rec = parseRecording(await (await fetch('/recording.json')).json());
      while (rec.frames.count === 0) {
        await new Promise((resolve) => setTimeout(resolve, 200));
        rec = parseRecording(await (await fetch('/recording.json')).json());
      }
      mark('decoded');
      start(rec, true, gfx);
    }
  } catch (e) {
    $('title').textContent = `cannot show this recording: ${e.message}`;
    throw e;
  }
}

main();
