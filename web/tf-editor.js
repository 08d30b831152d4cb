// The transfer-function editor: opacity points over the value histogram,
// above a bar of the colour map. Drag a point, click empty space to add one,
// double-click a point to remove it. Functions are ParaView colour-map JSON
// objects ({RGBPoints: [x,r,g,b,...], Points: [x,alpha,mid,sharp,...]}).
const HIT_PIXELS = 8, COLOUR_BAR = 14;

export class TransferFunctionEditor {
  constructor(canvas, onChange) {
    this.canvas = canvas;
    this.onChange = onChange;
    this.range = [0, 1];
    this.histogram = [];
    this.colours = [0, 0, 0, 0, 1, 1, 1, 1];
    this.points = [];  // [{x, a}] sorted by x
    this.dragging = -1;
    this.scheduled = false;
    canvas.addEventListener('pointerdown', (e) => this.down(e));
    canvas.addEventListener('pointermove', (e) => this.move(e));
    canvas.addEventListener('pointerup', () => { this.dragging = -1; });
    canvas.addEventListener('dblclick', (e) => this.remove(e));
  }

  setVolume(range, histogram) {
    this.range = range;
    this.histogram = histogram;
    this.draw();
  }

  setFunction(tf) {
    if (this.dragging >= 0) return;  // the user's drag wins over an echo of it
    this.colours = tf.RGBPoints;
    this.points = [];
    for (let i = 0; i + 1 < tf.Points.length; i += 4) this.points.push({ x: tf.Points[i], a: tf.Points[i + 1] });
    this.draw();
  }

  toJson() {
    return { RGBPoints: this.colours, Points: this.points.flatMap((p) => [p.x, p.a, 0.5, 0]) };
  }

  // canvas pixels <-> (value, alpha)
  plotHeight() { return this.canvas.height - COLOUR_BAR; }
  toPixel(p) {
    const [lo, hi] = this.range;
    return [((p.x - lo) / (hi - lo || 1)) * this.canvas.width, (1 - p.a) * this.plotHeight()];
  }
  fromEvent(e) {
    const r = this.canvas.getBoundingClientRect(), [lo, hi] = this.range;
    const px = ((e.clientX - r.left) / r.width) * this.canvas.width;
    const py = ((e.clientY - r.top) / r.height) * this.canvas.height;
    const clamp = (v, a, b) => Math.min(b, Math.max(a, v));
    return { x: lo + clamp(px / this.canvas.width, 0, 1) * (hi - lo), a: clamp(1 - py / this.plotHeight(), 0, 1), px, py };
  }
  hit(e) {
    const { px, py } = this.fromEvent(e);
    return this.points.findIndex((p) => {
      const [x, y] = this.toPixel(p);
      return Math.hypot(x - px, y - py) <= HIT_PIXELS;
    });
  }

  down(e) {
    this.canvas.setPointerCapture(e.pointerId);
    let i = this.hit(e);
    if (i < 0) {
      const { x, a } = this.fromEvent(e);
      this.points.push({ x, a });
      this.sortKeeping(this.points.length - 1);
      i = this.dragging;
    }
    this.dragging = i;
    this.changed();
  }

  move(e) {
    if (this.dragging < 0) return;
    const { x, a } = this.fromEvent(e);
    Object.assign(this.points[this.dragging], { x, a });
    this.sortKeeping(this.dragging);
    this.changed();
  }

  remove(e) {
    const i = this.hit(e);
    if (i < 0 || this.points.length <= 2) return;
    this.points.splice(i, 1);
    this.dragging = -1;
    this.changed();
  }

  // re-sort after a move, following the dragged point to its new index
  sortKeeping(index) {
    const moving = this.points[index];
    this.points.sort((p, q) => p.x - q.x);
    this.dragging = this.points.indexOf(moving);
  }

  changed() {
    this.draw();
    if (this.scheduled) return;
    this.scheduled = true;
    requestAnimationFrame(() => { this.scheduled = false; this.onChange(this.toJson()); });
  }

  colourAt(v) {
    const c = this.colours;
    if (v <= c[0]) return [c[1], c[2], c[3]];
    for (let i = 4; i < c.length; i += 4) {
      if (v <= c[i]) {
        const t = (v - c[i - 4]) / (c[i] - c[i - 4] || 1);
        return [1, 2, 3].map((k) => c[i - 4 + k] + t * (c[i + k] - c[i - 4 + k]));
      }
    }
    return c.slice(c.length - 3);
  }

  draw() {
    const g = this.canvas.getContext('2d'), w = this.canvas.width, h = this.plotHeight();
    const [lo, hi] = this.range;
    g.clearRect(0, 0, w, this.canvas.height);
    g.fillStyle = '#333';
    this.histogram.forEach((c, i) => {
      const bw = w / this.histogram.length;
      g.fillRect(i * bw, h * (1 - c), Math.ceil(bw), h * c);
    });
    for (let x = 0; x < w; ++x) {
      const [r, gr, b] = this.colourAt(lo + (x / w) * (hi - lo));
      g.fillStyle = `rgb(${r * 255},${gr * 255},${b * 255})`;
      g.fillRect(x, h, 1, COLOUR_BAR);
    }
    g.strokeStyle = '#fff';
    g.beginPath();
    this.points.forEach((p, i) => {
      const [x, y] = this.toPixel(p);
      if (i) g.lineTo(x, y); else g.moveTo(x, y);
    });
    g.stroke();
    g.fillStyle = '#fc4';
    for (const p of this.points) {
      const [x, y] = this.toPixel(p);
      g.fillRect(x - 3, y - 3, 6, 6);
    }
  }
}
