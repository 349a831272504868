// Measures how fast a viewer page opens in headless Chromium with software WebGL (SwiftShader,
// as on a machine without a GPU; chromium.mjs has the flags). "Open" is navigation start to the
// page's mark first_frame: the first frame with the robot and the course drawn, its pixels
// complete (web/src/main.js). Chromium's own start is not in it and is reported apart ("launch"),
// as is a blank page that only creates a WebGL context and clears it once ("blank"): what any
// WebGL page costs in this Chromium. Each run launches a fresh browser (a cold start: new GPU
// process, no shader cache), blank page first, then the viewer in a second fresh browser.
// Prints one JSON line per run and a summary line: median, min and max of every mark [ms], the
// page size and the 1-minute load average before and after (the machine's other work slows it).
// Usage: node scripts/measure.mjs VIEWER.html [--runs N] [--shot SHOT.png] [--at TIME_S]
import { statSync, writeFileSync, mkdtempSync } from 'node:fs';
import { loadavg, tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { parseArgs } from 'node:util';
import { launch } from './chromium.mjs';

const { values: opt, positionals } = parseArgs({
  allowPositionals: true,
  options: { runs: { type: 'string', default: '5' }, shot: { type: 'string' }, at: { type: 'string' } },
});
const file = positionals[0];
if (!file) {
  console.error('usage: measure.mjs VIEWER.html [--runs N] [--shot SHOT.png] [--at TIME_S]');
  process.exit(2);
}
const VIEWPORT = { width: 1280, height: 1100 };

// The blank page: a canvas as large as the viewer's, one WebGL2 context, one clear, read back.
const BLANK = `<!doctype html><canvas id="c" width="1280" height="616"></canvas><script>
const mark = (n) => { window.timings[n] = Math.round(performance.now()); };
window.timings = {};
mark('script');
const gl = document.getElementById('c').getContext('webgl2');
mark('context');
gl.clearColor(0.75, 0.83, 0.9, 1); gl.clear(gl.COLOR_BUFFER_BIT);
gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
mark('first_frame');
window.done = true;
</script>`;
const blankFile = join(mkdtempSync(join(tmpdir(), 'weaver-measure-')), 'blank.html');
writeFileSync(blankFile, BLANK);

/** Opens url in a freshly launched browser; returns {launch_ms, marks, errors} after ready(). */
async function openCold(url, isReady, readMarks, after) {
  const t0 = Date.now();
  const browser = await launch();
  const launchMs = Date.now() - t0;
  try {
    const page = await browser.newPage({ viewport: VIEWPORT });
    const errors = [];
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    page.on('pageerror', (e) => errors.push(String(e)));
    await page.goto(url);
    await page.waitForFunction(isReady, null, { timeout: 120000, polling: 50 });
    const marks = await page.evaluate(readMarks);
    if (after) await after(page);
    return { launch_ms: launchMs, marks, errors };
  } finally {
    await browser.close();
  }
}

async function viewerRun(shoot) {
  return openCold(pathToFileURL(resolve(file)).href,
    () => window.weaverViewer?.ready === true,
    () => {
      const nav = performance.getEntriesByType('navigation')[0];
      return { response_end: Math.round(nav.responseEnd), ...window.weaverViewer.timings };
    },
    shoot ? async (page) => {
      if (opt.at !== undefined) {
        await page.evaluate((v) => { window.weaverViewer.pause(); window.weaverViewer.setTime(v); }, parseFloat(opt.at));
      }
      await page.waitForTimeout(300);
      await page.screenshot({ path: opt.shot });
    } : null);
}

async function blankRun() {
  return openCold(pathToFileURL(blankFile).href, () => window.done === true, () => window.timings);
}

const median = (xs) => { const s = [...xs].sort((a, b) => a - b); const m = s.length >> 1; return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2; };

/** {name: {median, min, max}} over the runs' numeric fields. */
function summarise(runs) {
  const out = {};
  for (const name of Object.keys(runs[0])) {
    const xs = runs.map((r) => r[name]).filter((v) => typeof v === 'number');
    if (xs.length) out[name] = { median: median(xs), min: Math.min(...xs), max: Math.max(...xs) };
  }
  return out;
}

const runs = Math.max(1, parseInt(opt.runs, 10));
const loadBefore = loadavg()[0];
const viewer = [], blank = [], errors = [];
for (let i = 0; i < runs; i++) {
  const b = await blankRun();
  const v = await viewerRun(opt.shot && i === runs - 1);
  blank.push({ launch: b.launch_ms, ...b.marks });
  viewer.push({ launch: v.launch_ms, ...v.marks });
  errors.push(...v.errors);
  console.log(JSON.stringify({ run: i + 1, load1: +loadavg()[0].toFixed(2), viewer: viewer.at(-1), blank: blank.at(-1) }));
}
console.log(JSON.stringify({
  file, bytes: statSync(file).size, runs, load1_before: +loadBefore.toFixed(2), load1_after: +loadavg()[0].toFixed(2),
  open_ms: summarise(viewer).first_frame, viewer_ms: summarise(viewer), blank_ms: summarise(blank),
  console_errors: errors,
}));
