// The VOL2 viewer page: shows the frames `vol2 serve` renders, turns mouse
// and touch into view changes, and every control into a "set" message. The
// server echoes the settings to every page ("state"), so all pages agree.
import { Connection } from './connection.js';
import { CameraControl } from './camera-control.js';
import { TransferFunctionEditor } from './tf-editor.js';
import { drawLoadGraph } from './load-graph.js';
import { GeometryPanel } from './geometry-panel.js';
import { CutPlaneControl } from './cut-plane-control.js';
import { toHex } from './colour.js';

const $ = (id) => document.getElementById(id);
const image = $('image');

// What the page knows, also read by the browser tests.
const viewer = (window.vol2Viewer = {
  framesShown: 0, last: null, history: [], settings: null, version: 0, info: null, errors: [],
});

const wsUrl = `${location.protocol === 'https:' ? 'wss' : 'ws'}://${location.host}/ws`;
const connection = new Connection(wsUrl, {
  onFrame: showFrame,
  onMessage: receive,
  onStatus: (text) => { $('connection').textContent = text; unacknowledged = 0; },
});
const send = (message) => connection.send(message);

// The controls follow the server's state, but not while a change of this
// page's own is on its way: an older state would undo what the user just
// did. The server acknowledges each "set" after the state that includes it.
let unacknowledged = 0, latestState = null;
function request(message) {
  unacknowledged += 1;
  send(message);
}
const set = (fields) => request({ type: 'set', ...fields });

// the cut plane's drag first: it takes ctrl-drags before the camera sees them
const cutPlane = new CutPlaneControl(image, set, () => viewer.last?.camera || viewer.settings?.camera);
new CameraControl(image, send);
const geometry = new GeometryPanel({ request, set, showError });
const tfEditor = new TransferFunctionEditor($('tf-editor'), (tf) => set({ tf }));

// ---- frames --------------------------------------------------------------

// Decode one frame at a time; while one decodes, keep only the newest next.
let decoding = false, waiting = null;
const arrivals = [];

function showFrame(header, blob) {
  if (decoding) { waiting = [header, blob]; return; }
  decoding = true;
  createImageBitmap(blob)
    .then((bitmap) => {
      if (image.width !== bitmap.width || image.height !== bitmap.height) {
        image.width = bitmap.width;
        image.height = bitmap.height;
      }
      image.getContext('2d').drawImage(bitmap, 0, 0);
      bitmap.close();
      viewer.framesShown += 1;
      viewer.last = header;
      viewer.history.push({ seq: header.seq, version: header.version, spacing: header.spacing, adaptive: header.adaptive });
      if (viewer.history.length > 500) viewer.history.shift();
      showStats(header);
    })
    .catch((e) => showError(`cannot decode a frame: ${e}`))
    .finally(() => {
      decoding = false;
      if (waiting) { const next = waiting; waiting = null; showFrame(...next); }
    });
}

function levelText(h) {
  if (h.rock_frame >= 0) return `${h.spacing} px, cine ${h.rock_frame + 1}/${h.rock_frames}`;
  const partial = h.partial_phases > 1 ? `, phase ${h.partial_phase + 1}/${h.partial_phases}` : '';
  const adaptive = h.adaptive && h.adaptive !== 'off' ? ', adaptive' : '';
  return `${h.spacing} px${h.converged ? ' (finest)' : ''}${adaptive}${partial}`;
}

function showStats(h) {
  const now = performance.now();
  arrivals.push(now);
  while (arrivals[0] < now - 1000) arrivals.shift();
  $('fps').textContent = arrivals.length;
  $('level').textContent = levelText(h);
  $('level').dataset.spacing = h.spacing;
  $('rays').textContent = h.rays.toLocaleString();
  $('clients').textContent = h.clients;
  $('stages').innerHTML = Object.entries(h.ms)
    .map(([stage, ms]) => `<tr><td>${stage}</td><td>${ms.toFixed(1)} ms</td></tr>`).join('');
  if (!$('load-graph').hidden) drawLoadGraph($('load-graph'), h.casters);
}

// ---- messages ------------------------------------------------------------

let appliedState = null;
function receive(message) {
  if (message.type === 'state') latestState = message;
  // a refused change is answered by an error instead: the controls then
  // return to the server's settings
  if (message.type === 'ack' || message.type === 'error') unacknowledged = Math.max(0, unacknowledged - 1);
  const refused = message.type === 'error' && appliedState;
  if ((latestState || refused) && unacknowledged === 0) {
    appliedState = latestState || appliedState;
    latestState = null;
    applyState(appliedState);
  }
  if (message.type === 'ack' && message.mesh) geometry.loaded(message.mesh);
  if (message.type === 'error') { geometry.loaded(null); showError(message.message); }
  else if (message.type === 'view') download('vol2-view.json', JSON.stringify(message.camera, null, 1));
}

let errorTimer = 0;
function showError(text) {
  viewer.errors.push(text);
  $('error').textContent = text;
  $('error').hidden = false;
  clearTimeout(errorTimer);
  errorTimer = setTimeout(() => { $('error').hidden = true; }, 5000);
}

function download(name, text) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([text], { type: 'application/json' }));
  a.download = name;
  a.click();
  URL.revokeObjectURL(a.href);
}

// ---- controls ------------------------------------------------------------

function fillOptions(select, values, labels = values) {
  if (select.options.length >= values.length) return;
  select.innerHTML = values.map((v, i) => `<option value="${v}">${labels[i]}</option>`).join('');
}

function applyState({ settings, info, version }) {
  const first = !viewer.info;
  viewer.settings = settings;
  viewer.version = version;
  viewer.info = info;
  if (first) setUpControls(info);
  $('mode').value = settings.mode;
  $('size').value = String(settings.size[0]);
  $('filter').value = settings.filter;
  $('refine-on').checked = settings.refine[0] > settings.refine[1];
  if (settings.refine[0] > settings.refine[1]) $('refine-from').value = settings.refine[0];
  $('refine-to').value = settings.refine[1];
  $('adaptive').value = settings.adaptive;
  $('threshold').value = settings.threshold.toFixed(2);
  $('partial').value = String(settings.partial);
  $('rock').value = settings.rock;
  $('balance').value = settings.balance;
  $('casters').value = settings.casters;
  $('compositors').value = settings.compositors;
  $('overlay').checked = settings.overlay;
  $('load-graph').hidden = !settings.overlay;
  // shown at once with the last frame's loads, not only from the next frame on
  if (settings.overlay && viewer.last && viewer.last.casters) drawLoadGraph($('load-graph'), viewer.last.casters);
  $('tf-preset').value = settings.tf_preset;
  showLight(settings.lights[0].direction);
  showIsos(settings.isos);
  tfEditor.setFunction(settings.tf);
  geometry.show(settings);
  cutPlane.show(settings.cut);
  const iso = settings.mode === 'iso';
  $('iso-panel').hidden = !iso;
  $('tf-panel').hidden = iso;
}

function setUpControls(info) {
  fillOptions($('mode'), info.modes);
  fillOptions($('filter'), info.filters);
  const spacings = [1, 2, 4, 8, 16, 32, 64];
  fillOptions($('refine-from'), spacings);
  fillOptions($('refine-to'), spacings);
  for (const name of info.presets) $('tf-preset').add(new Option(name, name));
  $('casters').max = info.limits.casters;
  $('compositors').max = info.limits.compositors;
  $('casters').disabled = $('compositors').disabled = !info.limits.reshape;
  tfEditor.setVolume(info.range, info.histogram);
  geometry.setUp(info);
  cutPlane.setUp(info);

  const onChange = (id, make) => $(id).addEventListener('change', () => set(make($(id))));
  onChange('mode', (e) => ({ mode: e.value }));
  onChange('size', (e) => ({ size: [Number(e.value), Number(e.value)] }));
  onChange('filter', (e) => ({ filter: e.value }));
  onChange('adaptive', (e) => ({ adaptive: e.value }));
  onChange('threshold', (e) => ({ threshold: Number(e.value) }));
  onChange('partial', (e) => ({ partial: Number(e.value) }));
  onChange('rock', (e) => ({ rock: Number(e.value) }));
  onChange('balance', (e) => ({ balance: e.value }));
  onChange('casters', (e) => ({ casters: Number(e.value) }));
  onChange('compositors', (e) => ({ compositors: Number(e.value) }));
  onChange('overlay', (e) => ({ overlay: e.checked }));
  onChange('tf-preset', (e) => (e.value ? { tf_preset: e.value } : {}));
  for (const id of ['refine-on', 'refine-from', 'refine-to']) onChange(id, refineSetting);
  const lightSoon = oncePerAnimationFrame(sendLight);
  for (const id of ['light-azimuth', 'light-elevation']) $(id).addEventListener('input', lightSoon);
  $('add-iso').addEventListener('click', addIso);
  $('tf-load').addEventListener('change', loadTransferFunction);
  $('tf-save').addEventListener('click', () => download('vol2-tf.json', JSON.stringify([viewer.settings.tf], null, 1)));
}

function refineSetting() {
  const from = Number($('refine-from').value), to = Number($('refine-to').value);
  return { refine: $('refine-on').checked ? [Math.max(from, to), to] : [to, to] };
}

// A slider sends while it moves, but at most once per displayed frame.
function oncePerAnimationFrame(fn) {
  let pending = false;
  return () => {
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => { pending = false; fn(); });
  };
}

// ---- light: two angles in camera space (0, 0: a headlight) ------------------

function showLight([x, y, z]) {
  $('light-azimuth').value = Math.round((Math.atan2(x, z) * 180) / Math.PI);
  $('light-elevation').value = Math.round((Math.asin(Math.max(-1, Math.min(1, y))) * 180) / Math.PI);
}

function sendLight() {
  const az = (Number($('light-azimuth').value) * Math.PI) / 180;
  const el = (Number($('light-elevation').value) * Math.PI) / 180;
  const direction = [Math.sin(az) * Math.cos(el), Math.sin(el), Math.cos(az) * Math.cos(el)];
  set({ lights: [{ direction, intensity: viewer.settings.lights[0].intensity }] });
}

// ---- isosurfaces ---------------------------------------------------------

function showIsos(isos) {
  const box = $('isos');
  if (box.contains(document.activeElement)) return;  // do not fight the user's typing
  box.innerHTML = '';
  isos.forEach((s, i) => {
    const row = document.createElement('div');
    row.className = 'iso';
    row.innerHTML = `<input type="number" class="iso-value" step="any" value="${s.value}">
      <input type="color" class="iso-color" value="${toHex(s.color)}">
      <input type="range" class="iso-opacity" min="0" max="1" step="0.05" value="${s.opacity}">
      <button type="button" class="iso-remove" title="remove">×</button>`;
    row.querySelectorAll('input').forEach((input) => input.addEventListener('change', sendIsos));
    row.querySelector('.iso-remove').addEventListener('click', () => {
      if (box.children.length > 1) { row.remove(); sendIsos(); }
    });
    box.append(row);
  });
}

function currentIsos() {
  return [...$('isos').children].map((row) => ({
    value: Number(row.querySelector('.iso-value').value),
    color: row.querySelector('.iso-color').value,
    opacity: Number(row.querySelector('.iso-opacity').value),
  }));
}

function sendIsos() { set({ isos: currentIsos() }); }

function addIso() {
  const [lo, hi] = viewer.info.range;
  set({ isos: [...currentIsos(), { value: (lo + hi) / 2, color: '#e63319', opacity: 0.5 }] });
}

async function loadTransferFunction(event) {
  const file = event.target.files[0];
  if (!file) return;
  try {
    set({ tf: JSON.parse(await file.text()) });
  } catch (e) {
    showError(`${file.name}: not JSON (${e.message})`);
  }
  event.target.value = '';
}
