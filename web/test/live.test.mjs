// The live page of `weaver run --view PORT` in headless chromium. WEAVER_BIN is the weaver
// program, WEAVER_SCENARIO a short course; the test starts the run itself once the browser is
// up, so that the page sees the run grow.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { launch } from '../scripts/chromium.mjs';

const bin = process.env.WEAVER_BIN;
const scenario = process.env.WEAVER_SCENARIO;
if (!bin || !scenario) throw new Error('set WEAVER_BIN and WEAVER_SCENARIO');
const port = 20000 + (process.pid % 20000);
const url = `http://127.0.0.1:${port}/`;

async function waitForServer(deadline) {
  while (Date.now() < deadline) {
    try { if ((await fetch(url)).ok) return; } catch { /* not up yet */ }
    await new Promise((r) => setTimeout(r, 100));
  }
  throw new Error(`no server on ${url}`);
}

test('the live page grows with the run and reports its end', async () => {
  const browser = await launch();
  const out = mkdtempSync(join(tmpdir(), 'weaver-live-'));
  // The server lingers after the run (the test stops it at the end): on a loaded 2-core machine
  // the page (software WebGL) can take longer to start than the short run takes to finish, and
  // it must still be served to become ready and report the end.
  const run = spawn(bin, ['run', '--scenario', scenario, '--mode', 'non-adaptive', '--max-time', '15',
                          '--out', out, '--no-progress', '--view', String(port), '--view-linger', '300'],
                    { stdio: ['ignore', 'ignore', 'inherit'] });
  try {
    await waitForServer(Date.now() + 60000);
    const page = await browser.newPage({ viewport: { width: 900, height: 700 } });
    const errors = [];
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    page.on('pageerror', (e) => errors.push(String(e)));
    await page.goto(url);
    await page.waitForFunction(() => window.weaverViewer?.ready === true, null, { timeout: 120000 });
    const first = await page.evaluate(() => window.weaverViewer.recording.frames.count);
    await page.waitForFunction(() => document.getElementById('title').textContent.includes('run finished'),
      null, { timeout: 300000 });
    const last = await page.evaluate(() => window.weaverViewer.recording.frames.count);
    assert.ok(last > first, `frames ${first} -> ${last}`);
    // The page follows the newest frame while live.
    const t = await page.evaluate(() => window.weaverViewer.time());
    const end = await page.evaluate(() => { const f = window.weaverViewer.recording.frames; return f.t[f.count - 1]; });
    assert.ok(end - t < 0.5, `cursor at ${t} s, run ended at ${end} s`);
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
    run.kill();
  }
});
