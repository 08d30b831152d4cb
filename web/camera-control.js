// Mouse and touch on the image become "view" messages: drag orbits,
// right- or shift-drag pans, wheel or pinch zooms, double-click resets.
// Movements are summed and sent at most once per animation frame.
const DEGREES_PER_PIXEL = 0.4;

export class CameraControl {
  constructor(element, send) {
    this.element = element;
    this.send = send;
    this.pointers = new Map();  // pointerId -> {x, y}
    this.pending = { azimuth: 0, elevation: 0, panX: 0, panY: 0, dolly: 1 };
    this.scheduled = false;
    element.addEventListener('pointerdown', (e) => this.down(e));
    element.addEventListener('pointermove', (e) => this.move(e));
    element.addEventListener('pointerup', (e) => this.up(e));
    element.addEventListener('pointercancel', (e) => this.up(e));
    element.addEventListener('contextmenu', (e) => e.preventDefault());
    element.addEventListener('wheel', (e) => this.wheel(e), { passive: false });
    element.addEventListener('dblclick', () => this.send({ type: 'view', reset: true }));
  }

  down(e) {
    this.element.setPointerCapture(e.pointerId);
    this.pointers.set(e.pointerId, { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey });
  }

  up(e) { this.pointers.delete(e.pointerId); }

  move(e) {
    const p = this.pointers.get(e.pointerId);
    if (!p) return;
    const dx = e.clientX - p.x, dy = e.clientY - p.y;
    if (this.pointers.size === 2) this.pinch(e.pointerId, e.clientX, e.clientY);
    else if (p.pan) {
      const h = this.element.clientHeight || 1;
      this.pending.panX += dx / h;
      this.pending.panY -= dy / h;
    } else {
      this.pending.azimuth -= dx * DEGREES_PER_PIXEL;
      this.pending.elevation += dy * DEGREES_PER_PIXEL;
    }
    p.x = e.clientX;
    p.y = e.clientY;
    this.schedule();
  }

  // two fingers: the change of their distance zooms
  pinch(id, x, y) {
    const [a, b] = [...this.pointers.entries()];
    const other = a[0] === id ? b[1] : a[1], self = this.pointers.get(id);
    const before = Math.hypot(self.x - other.x, self.y - other.y);
    const after = Math.hypot(x - other.x, y - other.y);
    if (before > 0 && after > 0) this.pending.dolly *= after / before;
  }

  wheel(e) {
    e.preventDefault();
    this.pending.dolly *= Math.exp(-e.deltaY * 0.001);
    this.schedule();
  }

  schedule() {
    if (this.scheduled) return;
    this.scheduled = true;
    requestAnimationFrame(() => this.flush());
  }

  flush() {
    this.scheduled = false;
    const p = this.pending;
    const message = { type: 'view' };
    if (p.azimuth || p.elevation) message.orbit = { azimuth: p.azimuth, elevation: p.elevation };
    if (p.panX || p.panY) message.pan = [p.panX, p.panY];
    if (p.dolly !== 1) message.dolly = Math.min(20, Math.max(0.05, p.dolly));
    this.pending = { azimuth: 0, elevation: 0, panX: 0, panY: 0, dolly: 1 };
    if (Object.keys(message).length > 1) this.send(message);
  }
}
