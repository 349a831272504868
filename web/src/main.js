// The viewer page: loads the recording embedded in the page (or, live, from the server that
// runs the simulation), builds the scene and the plots, and runs play / pause / speed / scrub /
// follow. `window.weaverViewer` exposes the state for the browser tests.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { parseRecording, duration, segmentAt, indexAt } from './recording.js';
import { buildScene } from './scene.js';
import { PlotPanel, panelsOf, segmentEntryTimes } from './plots.js';
import { appendChunk } from './live.js';

const $ = (id) => document.getElementById(id);

const timings = {};
const stamp = (name) => { timings[name] = Math.round(performance.now()); };

function start(rec, live) {
  stamp('parsed');
  const canvas = $('scene');
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  stamp('renderer');
  let built = buildScene(rec);
  stamp('scene');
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
    panels = panelsOf(rec).map((p) => {
      const c = document.createElement('canvas');
      c.width = Math.max(host.clientWidth, 600); c.height = 130;
      c.className = 'plot';
      host.appendChild(c);
      return new PlotPanel(c, rec, p, entries);
    });
  }
  buildPlots();

  function resize() {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== w || canvas.height !== h) {
      renderer.setSize(w, h, false);
      camera.aspect = w / Math.max(h, 1);
      camera.updateProjectionMatrix();
    }
  }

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
    for (const panel of panels) panel.draw(t);
    const seg = segmentAt(rec, p.x);
    $('clock').textContent = `t = ${t.toFixed(2)} / ${t1().toFixed(2)} s   x = ${p.x.toFixed(2)} m   segment ${seg ? seg.name : '-'}`;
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
  $('follow').addEventListener('change', () => { follow = $('follow').checked; });
  $('overlay').addEventListener('change', () => { overlay = $('overlay').value; render(); });

  let wall = performance.now();
  function tick(now) {
    const dt = (now - wall) / 1000;
    wall = now;
    if (playing) {
      t += dt * speed;
      if (t >= t1()) { t = t1(); if (!live) { playing = false; $('play').textContent = 'play'; } }
      slider.value = String(t);
    }
    render();
    requestAnimationFrame(tick);
  }

  $('title').textContent = `${rec.meta.scenario} · ${rec.meta.mode} · seed ${rec.meta.seed}${live ? ' · LIVE' : ''}`;
  $('notes').textContent = [
    ...rec.meta.notes,
    'terrain map overlay: each stereo patch as it entered the map (the map itself blends overlapping patches)',
    'camera frustum drawn to 1 m',
  ].join(' · ');

  render();
  stamp('first_frame');
  window.weaverViewer = {
    timings,
    ready: true,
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
  requestAnimationFrame(tick);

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
          built = buildScene(rec);
          buildPlots();
        }
        if (atEnd) t = t1();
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
  stamp('script');
  const embedded = document.getElementById('recording');
  try {
    if (embedded && embedded.textContent.trim().length > 2) {
      start(parseRecording(embedded.textContent), false);
    } else {
      // Live: a page opened before the run's first frame waits for one (an empty recording has
      // no time axis to start from).
      let rec = parseRecording(await (await fetch('/recording.json')).json());
      while (rec.frames.count === 0) {
        await new Promise((resolve) => setTimeout(resolve, 200));
        rec = parseRecording(await (await fetch('/recording.json')).json());
      }
      start(rec, true);
    }
  } catch (e) {
    $('title').textContent = `cannot show this recording: ${e.message}`;
    throw e;
  }
}

main();
