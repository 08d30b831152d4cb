// What the browser tests share: a `vol2 serve` on a free port, headless
// Chromium (the system's /usr/bin/chromium) with one page on it, and ways to
// read the image and wait for the server.
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { mkdirSync } from 'node:fs';
import path from 'node:path';
import { chromium } from 'playwright-core';

const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';

// Starts the server on port 0 and reads the address it prints.
function startServer(vol2, args) {
  return new Promise((resolve, reject) => {
    const child = spawn(vol2, ['serve', ...args, '--port', '0'], { stdio: ['ignore', 'pipe', 'inherit'] });
    let out = '';
    child.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/http:\/\/[\d.]+:\d+\//);
      if (m) resolve({ child, url: m[0] });
    });
    child.on('exit', (code) => reject(new Error(`vol2 serve exited with ${code} before printing its address`)));
  });
}

// The server, the browser and a page open on the viewer; `prefix` names the
// screenshots. close() ends them all.
export async function openViewer({ vol2, artifacts, prefix, serveArgs }) {
  mkdirSync(artifacts, { recursive: true });
  const server = await startServer(vol2, serveArgs);
  const browser = await chromium.launch({ executablePath: CHROMIUM, args: ['--no-sandbox'] });
  const page = await browser.newPage({ viewport: { width: 1000, height: 800 } });
  page.on('pageerror', (e) => console.error('page error:', e.message));
  await page.goto(server.url);
  const close = async () => {
    await browser.close();
    server.child.kill();
  };
  const shot = (name) => page.screenshot({ path: path.join(artifacts, `${prefix}-${name}.png`), fullPage: true });
  return { server, browser, page, close, shot };
}

// The image canvas' pixels, RGB.
export const pixels = (page) =>
  page.evaluate(() => {
    const c = document.getElementById('image');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    return Array.from(d.filter((_, i) => i % 4 !== 3));
  });

export const meanDifference = (a, b) => {
  assert.equal(a.length, b.length, 'images of different sizes');
  let sum = 0;
  for (let i = 0; i < a.length; ++i) sum += Math.abs(a[i] - b[i]);
  return sum / a.length;
};

// Waits for a full-resolution frame showing the settings of `version` or later.
export async function waitForConverged(page, version) {
  await page.waitForFunction(
    (v) => { const f = window.vol2Viewer.last; return f && f.version >= v && f.converged; },
    version, { timeout: 30000 });
}

// Sends a change through the page's controls and waits for the server's echo.
export async function changeControl(page, action) {
  const before = await page.evaluate(() => window.vol2Viewer.version);
  await action();
  await page.waitForFunction((v) => window.vol2Viewer.version > v, before, { timeout: 10000 });
  return page.evaluate(() => window.vol2Viewer.version);
}
