// The viewer's Geometry panel in headless Chromium: a mesh loaded from a
// file shows where it projects and goes when removed; the box outline
// appears and disappears; the cut plane moves with its slider and with a
// ctrl-drag on the image, coarse while dragged. Screenshots go to the
// artifacts folder.
//
//   node geometry.test.mjs VOL2_COMMAND ARTIFACT_DIR
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { openViewer, pixels as pixelsOf, meanDifference, waitForConverged, changeControl } from './harness.mjs';

const [vol2 = '../../build/vol2', artifacts = '../../build/test-artifacts'] = process.argv.slice(2);
const SIZE = 256;
// the phantom of 64 voxels of 1 mm is centred: its box of voxel centres is +-31.5 mm
const HALF = 31.5;

let viewer, page, shot;

before(async () => {
  viewer = await openViewer({
    vol2, artifacts, prefix: 'geometry', serveArgs: ['shepp-logan:64', '--size', `${SIZE}x${SIZE}`],
  });
  ({ page, shot } = viewer);
  await page.waitForFunction(() => window.vol2Viewer.framesShown > 0 && window.vol2Viewer.settings, null, { timeout: 30000 });
  // still images to compare: no cine loop
  // (set without focusing it: a focused field would send again when it loses focus)
  await changeControl(page, () => page.evaluate(() => {
    const rock = document.getElementById('rock');
    rock.value = '0';
    rock.dispatchEvent(new Event('change'));
  }));
});

after(async () => { await viewer?.close(); });

// ---- helpers ---------------------------------------------------------------

const pixels = () => pixelsOf(page);
const latest = () => page.evaluate(() => window.vol2Viewer.version);
const state = () => page.evaluate(() => window.vol2Viewer.settings);

async function convergedImage() {
  await waitForConverged(page, await latest());
  return pixels();
}

const sub = (a, b) => a.map((v, i) => v - b[i]);
const dot = (a, b) => a.reduce((s, v, i) => s + v * b[i], 0);
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const unit = (a) => { const l = Math.hypot(...a); return a.map((v) => v / l); };

// The camera's axes (ParaView fields): forward, right, up.
function axes(camera) {
  const forward = unit(sub(camera.focal_point, camera.position));
  const right = unit(cross(forward, camera.view_up));
  return { forward, right, up: cross(right, forward) };
}

// Where a world point shows in the square image, in pixels.
function project(camera, p) {
  const { forward, right, up } = axes(camera);
  const d = sub(p, camera.position), z = dot(d, forward);
  const t = Math.tan((camera.view_angle * Math.PI) / 360);
  return [(0.5 + dot(d, right) / z / t / 2) * SIZE, (0.5 - dot(d, up) / z / t / 2) * SIZE];
}

// The largest change of one pixel (summed over RGB) within `r` of (x, y).
function changeNear(a, b, [x, y], r = 1) {
  let most = 0;
  for (let j = Math.round(y) - r; j <= Math.round(y) + r; ++j)
    for (let i = Math.round(x) - r; i <= Math.round(x) + r; ++i) {
      if (i < 0 || j < 0 || i >= SIZE || j >= SIZE) continue;
      const k = 3 * (j * SIZE + i);
      most = Math.max(most, Math.abs(a[k] - b[k]) + Math.abs(a[k + 1] - b[k + 1]) + Math.abs(a[k + 2] - b[k + 2]));
    }
  return most;
}

// Mean change per channel over the pixels for which `inside(x, y)` holds.
function meanChange(a, b, inside) {
  let sum = 0, n = 0;
  for (let y = 0; y < SIZE; ++y)
    for (let x = 0; x < SIZE; ++x) {
      if (!inside(x, y)) continue;
      const k = 3 * (y * SIZE + x);
      for (let c = 0; c < 3; ++c) sum += Math.abs(a[k + c] - b[k + c]);
      n += 3;
    }
  return sum / Math.max(1, n);
}

// ---- the tests ---------------------------------------------------------------

test('a mesh loaded from a file shows where it projects, in its colour, and goes when removed', async () => {
  const before = await convergedImage();
  const camera = (await page.evaluate(() => window.vol2Viewer.last.camera));
  // a square facing the camera, 24 mm across, in front of the volume (so that
  // nothing of the volume dims it)
  const { forward, right, up } = axes(camera);
  const radius = await page.evaluate(() => window.vol2Viewer.info.bounds.radius);
  const distance = Math.hypot(...sub(camera.focal_point, camera.position));
  assert.ok(distance > radius + 10, `the camera is outside the volume's bounding sphere (${distance})`);
  const centre = camera.focal_point.map((c, i) => c - (radius + 5) * forward[i]);
  const corner = (u, v) => centre.map((c, i) => c + 12 * (u * right[i] + v * up[i]));
  const corners = [corner(-1, -1), corner(1, -1), corner(1, 1), corner(-1, 1)];
  const obj = corners.map((p) => `v ${p.join(' ')}`).join('\n') + '\nf 1 2 3\nf 1 3 4\n';
  await page.fill('#mesh-color', '#ff0000');
  const v = await changeControl(page, () =>
    page.setInputFiles('#mesh-load', { name: 'square.obj', mimeType: 'text/plain', buffer: Buffer.from(obj) }));
  assert.equal((await state()).meshes.length, 1);
  assert.match(await page.textContent('#mesh-status'), /square\.obj: 2 triangles/);
  await waitForConverged(page, v);
  const withMesh = await pixels();
  await shot('mesh');

  const shown = corners.map((p) => project(camera, p));
  const xs = shown.map((p) => p[0]), ys = shown.map((p) => p[1]);
  const [x0, x1, y0, y1] = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
  const margin = 3, far = 10;
  const inner = (x, y) => x > x0 + margin && x < x1 - margin && y > y0 + margin && y < y1 - margin;
  const outer = (x, y) => x < x0 - far || x > x1 + far || y < y0 - far || y > y1 + far;
  const inside = meanChange(before, withMesh, inner), outside = meanChange(before, withMesh, outer);
  assert.ok(inside > 20, `the square's pixels change (mean ${inside.toFixed(1)})`);
  assert.ok(outside < 1.5, `pixels away from it do not (mean ${outside.toFixed(2)})`);
  let red = 0, green = 0, n = 0;
  for (let y = Math.ceil(y0 + margin); y < y1 - margin; ++y)
    for (let x = Math.ceil(x0 + margin); x < x1 - margin; ++x, ++n) red += withMesh[3 * (y * SIZE + x)], green += withMesh[3 * (y * SIZE + x) + 1];
  assert.ok(red / n > green / n + 40, `the square is red (mean red ${(red / n).toFixed(0)}, green ${(green / n).toFixed(0)})`);

  const removed = await changeControl(page, () => page.click('.mesh-remove'));
  assert.equal((await state()).meshes.length, 0);
  await waitForConverged(page, removed);
  const after = await pixels();
  assert.ok(meanDifference(before, after) < 0.5, 'the image is as before the mesh');
});

test('the box outline appears when toggled and disappears again', async () => {
  const before = await convergedImage();
  const camera = (await page.evaluate(() => window.vol2Viewer.last.camera));
  const v = await changeControl(page, () => page.check('#box'));
  assert.equal((await state()).box, true);
  await waitForConverged(page, v);
  const withBox = await pixels();
  await shot('box');
  // near each corner, along each of its edges: outside the phantom's silhouette
  let seen = 0, looked = 0;
  for (let c = 0; c < 8; ++c)
    for (let bit = 1; bit < 8; bit <<= 1) {
      if (c & bit) continue;
      const a = [0, 1, 2].map((k) => (c & (1 << k) ? HALF : -HALF));
      const b = [0, 1, 2].map((k) => ((c | bit) & (1 << k) ? HALF : -HALF));
      for (const t of [0.08, 0.92]) {
        const p = project(camera, a.map((ai, i) => ai + t * (b[i] - ai)));
        if (p[0] < 2 || p[1] < 2 || p[0] > SIZE - 3 || p[1] > SIZE - 3) continue;
        ++looked;
        if (changeNear(before, withBox, p) > 60) ++seen;
      }
    }
  assert.ok(looked >= 12, `points of the outline inside the image: ${looked}`);
  assert.ok(seen >= looked / 2, `the outline shows at ${seen} of ${looked} points near its corners`);
  assert.ok(meanDifference(before, withBox) < 8, 'lines, not a changed image');

  const off = await changeControl(page, () => page.uncheck('#box'));
  assert.equal((await state()).box, false);
  await waitForConverged(page, off);
  assert.ok(meanDifference(before, await pixels()) < 0.5, 'the outline is gone');
});

test('the cut plane clips, moves with its slider and with a ctrl-drag, coarse while dragged', async () => {
  const uncut = await convergedImage();
  let v = await changeControl(page, async () => {
    await page.selectOption('#cut-mode', 'clip');
  });
  v = await changeControl(page, () => page.check('#cut-enabled'));
  const cut = (await state()).cut;
  assert.equal(cut.enabled, true);
  assert.equal(cut.mode, 'clip');
  await waitForConverged(page, v);
  const clipped = await pixels();
  await shot('cut-clip');
  assert.ok(meanDifference(uncut, clipped) > 1, 'clipping changes the image');

  // the slider: along the normal, from the centre
  const radius = await page.evaluate(() => window.vol2Viewer.info.bounds.radius);
  const wanted = Math.round(30 * radius) / 100;
  v = await changeControl(page, () => page.fill('#cut-offset', String(wanted)));
  const moved = (await state()).cut;
  const offset = dot(sub(moved.point, (await page.evaluate(() => window.vol2Viewer.info.bounds.center))), unit(moved.normal));
  assert.ok(Math.abs(offset - wanted) < 1e-6 * radius, `the plane is where the slider says (${offset}, not ${wanted})`);
  await waitForConverged(page, v);
  const slid = await pixels();
  await shot('cut-slider');
  assert.ok(meanDifference(clipped, slid) > 1, 'moving the plane changes the image');

  // the angle sliders turn the normal
  v = await changeControl(page, () => page.fill('#cut-elevation', '0'));
  const turned = (await state()).cut.normal;
  assert.ok(Math.abs(turned[2]) < 1e-6 && Math.abs(Math.hypot(...turned) - 1) < 1e-6, `normal ${turned}`);
  await waitForConverged(page, v);
  const turnedImage = await pixels();
  await shot('cut-turned');
  assert.ok(meanDifference(slid, turnedImage) > 1, 'turning the plane changes the image');

  // a ctrl-drag moves the plane, not the camera
  const view = () => page.evaluate(() => fetch('/view.json').then((r) => r.json()));
  const cameraBefore = await view();
  const pointBefore = (await state()).cut.point;
  const since = await latest();
  const box = await page.locator('#image').boundingBox();
  const [x, y] = [box.x + box.width / 2, box.y + box.height / 2];
  await page.keyboard.down('Control');
  await page.mouse.move(x, y);
  await page.mouse.down();
  for (let i = 1; i <= 10; ++i) await page.mouse.move(x - 4 * i, y + 2 * i);
  await page.mouse.up();
  await page.keyboard.up('Control');
  await page.waitForFunction((v) => window.vol2Viewer.version > v, since, { timeout: 10000 });
  // the page sends the plane once per animation frame, so on a busy machine
  // the frames of an early move's position may converge before the last
  // move's position is sent: wait until the plane stays where it is
  let pointAfter = null;
  for (let tries = 0; tries < 20; ++tries) {
    await page.waitForFunction(() => {
      const w = window.vol2Viewer;
      return w.last && w.last.converged && w.last.version === w.version;
    }, null, { timeout: 30000 });
    const point = (await state()).cut.point;
    if (pointAfter && point.every((c, i) => c === pointAfter[i])) break;
    pointAfter = point;
    await page.waitForTimeout(300);
  }
  const shift = Math.hypot(...sub(pointAfter, pointBefore));
  assert.ok(shift > 1, `the plane moved ${shift} mm`);
  assert.deepEqual(await view(), cameraBefore, 'the camera did not move');
  const spacings = await page.evaluate((v) => window.vol2Viewer.history.filter((h) => h.version > v).map((h) => h.spacing), since);
  assert.ok(spacings.some((s) => s > 1), `coarse frames while dragging, saw spacings ${spacings}`);
  assert.equal(spacings.at(-1), 1);
  const dragged = await pixels();
  await shot('cut-dragged');
  assert.ok(meanDifference(turnedImage, dragged) > 0.5, 'dragging the plane changes the image');

  // slice in place instead of clipping
  v = await changeControl(page, () => page.selectOption('#cut-mode', 'slice'));
  await waitForConverged(page, v);
  await shot('cut-slice');
  assert.ok(meanDifference(dragged, await pixels()) > 1, 'a slice in place differs from a clip');
});

test('isocontours on the cut plane at the levels typed, gone when cleared', async () => {
  const plain = await convergedImage();  // the slice in place, no contours yet
  const { source, range: [lo, hi] } = await page.evaluate(() => window.vol2Viewer.info.contours);
  assert.ok(source.length > 0 && hi > lo, 'the page is told what the contours are of');
  const levels = [lo + 0.3 * (hi - lo), lo + 0.6 * (hi - lo)];
  let v = await changeControl(page, async () => {
    await page.fill('#cut-contours', levels.map((l) => l.toPrecision(6)).join(', '));
    await page.press('#cut-contours', 'Enter');
  });
  const shown = (await state()).cut.contours;
  assert.equal(shown.length, 2);
  shown.forEach((l, i) => assert.ok(Math.abs(l - levels[i]) < 1e-4 * (hi - lo), `level ${l}, typed ${levels[i]}`));
  await waitForConverged(page, v);
  const lined = await pixels();
  await shot('cut-contours');
  const changed = meanDifference(plain, lined);
  assert.ok(changed > 0.05 && changed < 8, `lines on the plane, not a changed image (${changed})`);

  v = await changeControl(page, async () => {
    await page.fill('#cut-contours', '');
    await page.press('#cut-contours', 'Enter');
  });
  assert.deepEqual((await state()).cut.contours, []);
  await waitForConverged(page, v);
  assert.ok(meanDifference(plain, await pixels()) < 0.5, 'the lines are gone');
});
