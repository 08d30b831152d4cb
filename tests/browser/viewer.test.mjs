// The viewer in real headless Chromium (the system's /usr/bin/chromium,
// driven by playwright-core): it starts `vol2 serve` on a free port and acts
// as a user would. Screenshots go to the artifacts folder.
//
//   node viewer.test.mjs VOL2_COMMAND ARTIFACT_DIR
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { openViewer, pixels as pixelsOf, meanDifference, waitForConverged as converged, changeControl as change } from './harness.mjs';

const [vol2 = '../../build/vol2', artifacts = '../../build/test-artifacts'] = process.argv.slice(2);

let viewer, browser, page, server, shot;

before(async () => {
  viewer = await openViewer({ vol2, artifacts, prefix: 'viewer', serveArgs: ['shepp-logan:64', '--size', '256x256'] });
  ({ browser, page, server, shot } = viewer);
});

after(async () => { await viewer?.close(); });

const pixels = () => pixelsOf(page);
const waitForConverged = (version) => converged(page, version);
const changeControl = (action) => change(page, action);

// The converged frame of the view after a drag: on a busy machine the view
// can converge between two of the drag's moves, so a converged frame counts
// once no newer view has followed it for a while.
async function waitForViewAtRest(version) {
  for (let v = version; ;) {
    await waitForConverged(v);
    await page.waitForTimeout(400);
    const last = await page.evaluate(() => window.vol2Viewer.last);
    if (last.converged && last.version === v) return;
    v = Math.max(v, last.version);
  }
}

// ---- the tests, in the order a user meets them --------------------------------

test('the page loads and shows a non-blank image', async () => {
  await page.waitForFunction(() => window.vol2Viewer.framesShown > 0, null, { timeout: 30000 });
  const p = await pixels();
  const lit = p.filter((v) => v > 20).length;
  assert.ok(lit > p.length * 0.02, `only ${lit} of ${p.length} channels lit`);
  await shot('first-frame');
});

test('after a pause the refinement level reaches full resolution', async () => {
  // a still image to compare against: no cine loop
  const v = await changeControl(() => page.fill('#rock', '0').then(() => page.dispatchEvent('#rock', 'change')));
  await waitForConverged(v);
  assert.equal(await page.textContent('#level'), '1 px (finest)');
  // a quicker frame first: a coarser level, or (the default) one sampled adaptively
  const frames = await page.evaluate((v) => window.vol2Viewer.history.filter((h) => h.version >= v), v);
  assert.ok(frames.some((h) => h.spacing > 1 || h.adaptive !== 'off'),
    `a coarser or adaptive frame first, saw ${frames.map((h) => `${h.spacing} px ${h.adaptive}`)}`);
  await shot('converged');
});

test('with adaptive sampling (the default) a pause ends on the image without it', async () => {
  // Focus moves change nothing more: a field edited before sends its change
  // again when it loses focus, which would start the schedule over.
  await page.evaluate(() => document.activeElement?.blur());
  const choose = async (adaptive) => {
    await page.selectOption('#adaptive', adaptive);
    await page.waitForFunction((a) => window.vol2Viewer.settings?.adaptive === a, adaptive, { timeout: 10000 });
    await waitForConverged(await page.evaluate(() => window.vol2Viewer.version));
  };
  assert.equal(await page.inputValue('#adaptive'), 'partial', 'vol2 serve samples adaptively by default');
  await choose('off');
  const exact = await pixels();
  const threshold = await page.evaluate(() => window.vol2Viewer.settings.threshold);  // the server's default
  // a loose threshold: the adaptive frame alone would visibly differ
  await page.fill('#threshold', '0.2');
  await page.locator('#threshold').blur();
  await choose('partial');
  assert.equal(await page.textContent('#level'), '1 px (finest)');
  const last = await page.evaluate(() => window.vol2Viewer.last);
  assert.equal(last.adaptive, 'off', 'the converged frame is cast whole');
  const d = meanDifference(exact, await pixels());
  assert.equal(d, 0, `mean difference ${d} from the image without adaptive sampling`);
  // back to the default threshold for the tests after this one
  await page.fill('#threshold', String(threshold));
  await page.locator('#threshold').blur();
  await page.waitForFunction((t) => Math.abs(window.vol2Viewer.settings?.threshold - t) < 1e-6, threshold, { timeout: 10000 });
});

test('a drag changes the image, coarse while moving, then refines to full', async () => {
  const before = await pixels();
  const version = await page.evaluate(() => window.vol2Viewer.last.version);
  const box = await page.locator('#image').boundingBox();
  const [x, y] = [box.x + box.width / 2, box.y + box.height / 2];
  await page.mouse.move(x, y);
  await page.mouse.down();
  for (let i = 1; i <= 10; ++i) await page.mouse.move(x + 12 * i, y + 4 * i);
  await page.mouse.up();
  await waitForViewAtRest(version + 1);
  const after = await pixels();
  const d = meanDifference(before, after);
  assert.ok(d > 1, `mean difference ${d} after orbiting`);
  const spacings = await page.evaluate((v) => window.vol2Viewer.history.filter((h) => h.version > v).map((h) => h.spacing), version);
  // coarse frames while moving: the first after each move is the coarsest
  // level, but a frame the page has not taken yet is replaced by a newer one
  // (the outbox keeps the newest), so on a busy machine the page may see a
  // drag's frames from the next level on
  assert.ok(spacings.some((s) => s > 1), `coarse frames while dragging, saw spacings ${spacings}`);
  assert.equal(spacings.at(-1), 1);
  await shot('after-drag');
});

test('changing the mode and an isosurface value changes the image', async () => {
  const dvr = await pixels();
  let v = await changeControl(() => page.selectOption('#mode', 'iso'));
  await waitForConverged(v);
  const iso = await pixels();
  assert.ok(meanDifference(dvr, iso) > 1, 'iso differs from dvr');
  await shot('iso');

  const [lo, hi] = await page.evaluate(() => window.vol2Viewer.info.range);
  v = await changeControl(async () => {
    await page.fill('.iso-value', String(lo + 0.15 * (hi - lo)));
    await page.dispatchEvent('.iso-value', 'change');
  });
  await waitForConverged(v);
  const isoLow = await pixels();
  assert.ok(meanDifference(iso, isoLow) > 1, 'a lower isovalue shows a different surface');
  await shot('iso-lower-value');
});

test('the load bar graph appears when toggled', async () => {
  assert.equal(await page.isVisible('#load-graph'), false);
  const v = await changeControl(() => page.check('#overlay'));
  await waitForConverged(v);
  // the settings that show it may come a message later than the version
  // waited for (a state the server sent before it): wait, a bounded time
  await page.waitForSelector('#load-graph', { state: 'visible', timeout: 10000 });
  const colouredPixels = () => {
    const c = document.getElementById('load-graph');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i + 3] > 0 && (d[i] > 100 || d[i + 1] > 100 || d[i + 2] > 100)) ++n;
    return n;
  };
  await page.waitForFunction(`(${colouredPixels})() > 50`, null, { timeout: 10000 }).catch(() => {});
  const barPixels = await page.evaluate(colouredPixels);
  assert.ok(barPixels > 50, `bars drawn (${barPixels} coloured pixels)`);
  await shot('load-display');
});

test('the current image and view can be saved', async () => {
  const png = await page.evaluate(async () => {
    const r = await fetch('/snapshot.png');
    const b = new Uint8Array(await r.arrayBuffer());
    return { type: r.headers.get('content-type'), magic: Array.from(b.slice(1, 4)) };
  });
  assert.equal(png.type, 'image/png');
  assert.deepEqual(png.magic, [80, 78, 71]);  // "PNG"
  const view = await page.evaluate(() => fetch('/view.json').then((r) => r.json()));
  for (const key of ['position', 'focal_point', 'view_up', 'view_angle']) assert.ok(key in view, key);
});

test('a second tab sees and controls the same session', async () => {
  const second = await browser.newPage();
  try {
    await second.goto(server.url);
    await second.waitForFunction(() => window.vol2Viewer.framesShown > 0 && window.vol2Viewer.settings, null, { timeout: 30000 });
    assert.equal(await second.evaluate(() => window.vol2Viewer.settings.mode), 'iso', 'the first tab chose iso');
    const before = await page.evaluate(() => window.vol2Viewer.version);
    await second.selectOption('#mode', 'mip');
    await page.waitForFunction((v) => window.vol2Viewer.version > v, before, { timeout: 10000 });
    assert.equal(await page.inputValue('#mode'), 'mip', 'the first tab follows the second');
    // frames rendered since then count both pages
    await second.waitForFunction(() => window.vol2Viewer.last.clients === 2, null, { timeout: 10000 });
    assert.equal(await second.textContent('#clients'), '2');
  } finally {
    await second.close();
  }
});
