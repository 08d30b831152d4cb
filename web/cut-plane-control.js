// The cut plane: its checkboxes and sliders, and dragging it on the image.
// The plane is shown as an offset along its normal from the volume's centre
// and the normal's two angles (azimuth in the world x-y plane from +x,
// elevation towards +z); the server holds it as a point and a normal.
// Ctrl-drag on the image (or any drag with "drag moves the plane" checked)
// slides the plane along its normal, following the pointer; like a camera
// drag, changes are sent at most once per animation frame, so the server
// renders coarse frames while it moves and refines when it stops.
const DEG = Math.PI / 180;
const $ = (id) => document.getElementById(id);

const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const unit = (a) => { const l = Math.hypot(...a) || 1; return a.map((c) => c / l); };

export class CutPlaneControl {
  // image: the canvas; set(fields): sends a "set"; camera(): the camera of
  // the frame shown (ParaView fields).
  constructor(image, set, camera) {
    this.image = image;
    this.set = set;
    this.camera = camera;
    this.center = [0, 0, 0];
    this.radius = 1;
    this.drag = null;  // {pointerId, x, y} while the plane is dragged
    this.scheduled = false;
    // before the camera's listener: a drag taken here does not also orbit
    image.addEventListener('pointerdown', (e) => this.down(e));
    image.addEventListener('pointermove', (e) => this.move(e));
    image.addEventListener('pointerup', (e) => this.up(e));
    image.addEventListener('pointercancel', (e) => this.up(e));
  }

  // Once the volume is known: where the offset slider reaches, the presets.
  setUp(info) {
    this.center = info.bounds.center;
    this.radius = info.bounds.radius || 1;
    const offset = $('cut-offset');
    offset.min = String(-this.radius);
    offset.max = String(this.radius);
    offset.step = 'any';  // a drag moves it smoothly
    for (const name of info.presets) $('cut-colormap').add(new Option(name, name));
    const change = (id, make) => $(id).addEventListener('change', () => this.set({ cut: make($(id)) }));
    change('cut-enabled', (e) => ({ enabled: e.checked }));
    change('cut-mode', (e) => ({ mode: e.value }));
    change('cut-textured', (e) => ({ textured: e.checked }));
    change('cut-colormap', (e) => ({ colormap: e.value }));
    change('cut-opacity', (e) => ({ opacity: Number(e.value) }));
    // the levels as typed (the server refuses what is not a number, naming the field)
    change('cut-contours', (e) => ({ contours: e.value.split(/[\s,]+/).filter((t) => t).map(Number) }));
    const [lo, hi] = info.contours.range;
    $('cut-contours-of').textContent = `${info.contours.source.split('/').pop()} (${+lo.toPrecision(4)}..${+hi.toPrecision(4)})`;
    for (const id of ['cut-offset', 'cut-azimuth', 'cut-elevation'])
      $(id).addEventListener('input', () => this.schedule());
  }

  // The server's cut plane into the controls (not while the user moves it).
  show(cut) {
    $('cut-enabled').checked = cut.enabled;
    $('cut-mode').value = cut.mode;
    $('cut-textured').checked = cut.textured;
    $('cut-opacity').value = cut.opacity;
    if (cut.colormap) $('cut-colormap').value = cut.colormap;
    if (document.activeElement?.id !== 'cut-contours') $('cut-contours').value = cut.contours.join(', ');
    const moving = this.drag || this.scheduled || ['cut-offset', 'cut-azimuth', 'cut-elevation'].includes(document.activeElement?.id);
    if (moving) return;
    const n = unit(cut.normal);
    $('cut-azimuth').value = Math.round(Math.atan2(n[1], n[0]) / DEG);
    $('cut-elevation').value = Math.round(Math.asin(Math.max(-1, Math.min(1, n[2]))) / DEG);
    $('cut-offset').value = dot(sub(cut.point, this.center), n);
  }

  normal() {
    const az = Number($('cut-azimuth').value) * DEG, el = Number($('cut-elevation').value) * DEG;
    return [Math.cos(el) * Math.cos(az), Math.cos(el) * Math.sin(az), Math.sin(el)];
  }

  // ---- dragging ----------------------------------------------------------

  takes(e) { return $('cut-enabled').checked && (e.ctrlKey || $('cut-drag').checked); }

  down(e) {
    if (!this.takes(e)) return;
    e.stopImmediatePropagation();
    this.image.setPointerCapture(e.pointerId);
    this.drag = { pointerId: e.pointerId, x: e.clientX, y: e.clientY };
  }

  move(e) {
    if (!this.drag || e.pointerId !== this.drag.pointerId) return;
    e.stopImmediatePropagation();
    const dx = e.clientX - this.drag.x, dy = e.clientY - this.drag.y;
    this.drag.x = e.clientX;
    this.drag.y = e.clientY;
    const slider = $('cut-offset');
    const offset = Number(slider.value) + this.alongNormal(dx, dy);
    slider.value = String(Math.max(-this.radius, Math.min(this.radius, offset)));
    this.schedule();
  }

  up(e) {
    if (this.drag && e.pointerId === this.drag.pointerId) this.drag = null;
  }

  // How far along the normal a pointer movement of (dx, dy) pixels takes
  // the plane: the plane follows the pointer where the normal shows on the
  // screen; seen edge-on... face-on, the vertical movement pushes it.
  alongNormal(dx, dy) {
    const c = this.camera();
    if (!c) return 0;
    const forward = unit(sub(c.focal_point, c.position));
    const right = unit(cross(forward, c.view_up)), up = cross(right, forward);
    const distance = Math.hypot(...sub(c.focal_point, c.position));
    const perPixel = (2 * distance * Math.tan((c.view_angle * DEG) / 2)) / (this.image.clientHeight || 1);
    const n = this.normal(), sx = dot(n, right), sy = dot(n, up), s2 = sx * sx + sy * sy;
    if (s2 < 0.04) return -dy * perPixel;
    return ((dx * sx - dy * sy) / s2) * perPixel;
  }

  // ---- sending -----------------------------------------------------------

  schedule() {
    if (this.scheduled) return;
    this.scheduled = true;
    requestAnimationFrame(() => {
      this.scheduled = false;
      const n = this.normal(), t = Number($('cut-offset').value);
      this.set({ cut: { point: this.center.map((c, i) => c + t * n[i]), normal: n } });
    });
  }
}
