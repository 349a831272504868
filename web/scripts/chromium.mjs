// Launches Debian's chromium headless through playwright-core (no browser download): shared by
// the browser tests and the measuring / screenshot script.
import { chromium } from 'playwright-core';
import { existsSync } from 'node:fs';

/** Path of the system chromium, or null. WEAVER_CHROMIUM overrides. */
export function chromiumPath() {
  for (const p of [process.env.WEAVER_CHROMIUM, '/usr/bin/chromium', '/usr/bin/chromium-browser']) {
    if (p && existsSync(p)) return p;
  }
  return null;
}

function glFlags() {
  const custom = process.env.WEAVER_CHROMIUM_GL?.trim();
  return custom ? custom.split(/\s+/) : ['--use-angle=swiftshader-webgl', '--enable-unsafe-swiftshader'];
}

/**
 * A headless browser with software WebGL (SwiftShader), as on a machine without a GPU.
 * SwiftShader for WebGL only (--use-angle=swiftshader-webgl, the compositor in software): with
 * --use-angle=swiftshader, which runs the whole GPU process on it, creating the first WebGL
 * context took about 2 s more in Debian's chromium 156 (measured with web/scripts/measure.mjs,
 * docs/recording.md "Opening time"). WEAVER_CHROMIUM_GL replaces these GL flags (space separated),
 * to compare back-ends.
 */
export async function launch() {
  const executablePath = chromiumPath();
  if (!executablePath) throw new Error('chromium not found (apt-get install chromium)');
  return chromium.launch({
    executablePath,
    headless: true,
    args: [...glFlags(), '--no-sandbox', '--disable-gpu-sandbox', '--allow-file-access-from-files'],
  });
}
