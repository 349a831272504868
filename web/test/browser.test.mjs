// The viewer in a real browser (Debian chromium, headless, software WebGL) driven by
// playwright-core. WEAVER_VIEWER_HTML names a page written by `weaver view`
// (tests/integration/browser_test.sh makes one from a short run).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { launch } from '../scripts/chromium.mjs';
import { parseRecording, bodyPoseAt, torsoIndex } from '../src/recording.js';

const file = process.env.WEAVER_VIEWER_HTML;
if (!file) throw new Error('set WEAVER_VIEWER_HTML to a page written by `weaver view`');

// The recording as embedded in the page, read here independently of the page's own code.
function embeddedRecording() {
  const html = readFileSync(file, 'utf8');
  const m = html.match(/<script id="recording" type="application\/json">([\s\S]*?)<\/script>/);
  assert.ok(m, 'page embeds a recording');
  return parseRecording(m[1].replaceAll('<\\/', '</'));
}

let browser, page;
const errors = [];

before(async () => {
  browser = await launch();
  page = await browser.newPage({ viewport: { width: 1100, height: 900 } });
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(pathToFileURL(resolve(file)).href);
  await page.waitForFunction(() => window.weaverViewer?.ready === true, null, { timeout: 120000 });
  await page.evaluate(() => window.weaverViewer.pause());
});

after(async () => { await browser?.close(); });

/**
 * Statistics of the WebGL canvas pixels: distinct colours (coarse), luminance spread, and how
 * many sampled pixels changed since the previous call (the image stays in the page).
 */
async function canvasStats() {
  return page.evaluate(() => {
    const c = document.getElementById('scene');
    const copy = document.createElement('canvas');
    copy.width = c.width; copy.height = c.height;
    const g = copy.getContext('2d');
    g.drawImage(c, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const colours = new Set();
    let sum = 0, sum2 = 0, n = 0, changed = 0;
    const prev = window.__lastImage;
    for (let i = 0; i < d.length; i += 4 * 7) {
      if (prev && Math.abs(prev[i] - d[i]) > 10) changed++;
      colours.add(((d[i] >> 4) << 8) | ((d[i + 1] >> 4) << 4) | (d[i + 2] >> 4));
      const l = 0.3 * d[i] + 0.59 * d[i + 1] + 0.11 * d[i + 2];
      sum += l; sum2 += l * l; n++;
    }
    window.__lastImage = d;
    return { colours: colours.size, std: Math.sqrt(sum2 / n - (sum / n) ** 2), changed };
  });
}

/** Column of each plot's time cursor: the column with the most pure-red pixels. */
async function cursorColumns() {
  return page.evaluate(() => [...document.querySelectorAll('canvas.plot')].map((c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    const count = new Array(c.width).fill(0);
    for (let i = 0; i < d.length; i += 4) {
      if (d[i] === 255 && d[i + 1] === 0 && d[i + 2] === 0) count[(i / 4) % c.width]++;
    }
    let best = -1;
    for (let x = 0; x < c.width; x++) if (best < 0 || count[x] > count[best]) best = x;
    return { column: count[best] > 20 ? best : -1, width: c.width };
  }));
}

async function scrubTo(t) {
  await page.evaluate((v) => {
    const s = document.getElementById('time');
    s.value = String(v);
    s.dispatchEvent(new Event('input'));
  }, t);
}

test('loads from file:// without console errors', () => {
  assert.deepEqual(errors, []);
});

test('the start is marked in order, the first frame drawn before the plots', async () => {
  const order = ['script', 'renderer', 'parsed', 'decoded', 'scene', 'first_frame', 'plots'];
  const { timings, marks } = await page.evaluate(() => ({
    timings: window.weaverViewer.timings,
    marks: performance.getEntriesByType('mark').map((m) => m.name),
  }));
  for (const name of order) {
    assert.ok(Number.isFinite(timings[name]), `no mark ${name}: ${JSON.stringify(timings)}`);
    assert.ok(marks.includes(`weaver:${name}`), `no performance mark weaver:${name}`);
  }
  for (let i = 1; i < order.length; i++) {
    assert.ok(timings[order[i - 1]] <= timings[order[i]], `${order[i - 1]} after ${order[i]}: ${JSON.stringify(timings)}`);
  }
  // The browser the tests launch has no GPU: the page must have noticed (no multisampling).
  assert.equal(await page.evaluate(() => window.weaverViewer.softwareWebgl), true);
});

test('the segment names are shown over the 3D view', async () => {
  const rec = embeddedRecording();
  const labels = await page.evaluate(() => [...document.querySelectorAll('#labels .label')].map((l) => l.textContent));
  assert.equal(labels.length, rec.terrain.segments.length);
  for (const s of rec.terrain.segments) assert.ok(labels.some((l) => l.startsWith(`${s.name} `)), `no label for ${s.name}`);
});

test('the 3D canvas is not blank', async () => {
  const s = await canvasStats();
  assert.ok(s.colours > 30, `only ${s.colours} colours`);
  assert.ok(s.std > 8, `luminance spread ${s.std}`);
});

test('scrubbing moves the robot to where the recording has it', async () => {
  const rec = embeddedRecording();
  const t0 = rec.frames.t[0];
  const t1 = rec.frames.t[rec.frames.count - 1];
  const ta = t0 + 0.2 * (t1 - t0), tb = t0 + 0.9 * (t1 - t0);
  await scrubTo(ta);
  const pa = await page.evaluate(() => window.weaverViewer.torsoPosition());
  await canvasStats();
  await scrubTo(tb);
  const pb = await page.evaluate(() => window.weaverViewer.torsoPosition());
  const { changed } = await canvasStats();
  for (const [p, t] of [[pa, ta], [pb, tb]]) {
    const want = bodyPoseAt(rec, torsoIndex(rec), t).p;
    for (let k = 0; k < 3; k++) assert.ok(Math.abs(p[k] - want[k]) < 1e-4, `t ${t}: ${p} vs ${want}`);
  }
  assert.ok(pb[0] - pa[0] > 0.1, `robot moved only ${pb[0] - pa[0]} m along x`);
  assert.ok(changed > 500, `only ${changed} sampled pixels changed`);
});

test('the plots follow the time cursor, all in step', async () => {
  const rec = embeddedRecording();
  const t0 = rec.signals.columns.t[0];
  const t1 = rec.signals.columns.t[rec.signals.count - 1];
  await scrubTo(t0 + 0.25 * (t1 - t0));
  const a = await cursorColumns();
  await scrubTo(t0 + 0.75 * (t1 - t0));
  const b = await cursorColumns();
  assert.ok(a.length >= 4, `${a.length} plot panels`);
  for (let i = 0; i < a.length; i++) {
    assert.ok(a[i].column > 0 && b[i].column > 0, `panel ${i}: no cursor found`);
    // Half the time span is about half the plot width (margins 76 px).
    const moved = b[i].column - a[i].column;
    const half = (a[i].width - 76) / 2;
    assert.ok(Math.abs(moved - half) < 4, `panel ${i}: cursor moved ${moved} px, expected ${half}`);
    assert.equal(a[i].column, a[0].column, 'panels share the time axis');
  }
});

test('play advances time and pause stops it', async () => {
  await scrubTo(0);
  await page.click('#play');
  await page.waitForTimeout(800);
  await page.click('#play');
  const t = await page.evaluate(() => window.weaverViewer.time());
  assert.ok(t > 0.1, `time ${t} after playing`);
  await page.waitForTimeout(300);
  assert.equal(await page.evaluate(() => window.weaverViewer.time()), t);
});

test('footholds and terrain-map patches appear as time passes', async () => {
  const rec = embeddedRecording();
  await scrubTo(rec.frames.t[0]);
  const early = await page.evaluate(() => window.weaverViewer.footholdsShown());
  const end = rec.frames.t[rec.frames.count - 1];
  await scrubTo(end);
  const late = await page.evaluate(() => window.weaverViewer.footholdsShown());
  assert.ok(late > early, `footholds ${early} -> ${late}`);
  const patches = await page.evaluate(() => window.weaverViewer.patchesShown());
  assert.equal(patches, rec.patches.filter((p) => p.t <= end).length);
});
