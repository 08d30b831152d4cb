// The test display's bar graph (paper Plate 4): each caster's casting time
// in this frame, normalized to the busiest caster.
const COLOURS = ['#d93333', '#3359e6', '#33bf4d', '#e6b31a', '#b34dcc', '#1ab3cc'];

export function drawLoadGraph(canvas, casters) {
  const g = canvas.getContext('2d');
  g.clearRect(0, 0, canvas.width, canvas.height);
  const busiest = Math.max(...casters.map((c) => c.seconds), 0);
  if (!casters.length || busiest <= 0) return;
  const pad = 6, w = (canvas.width - 2 * pad) / casters.length, h = canvas.height - 2 * pad - 12;
  g.font = '10px sans-serif';
  g.fillStyle = '#aaa';
  g.fillText(`caster load (busiest ${(busiest * 1000).toFixed(1)} ms)`, pad, 10);
  casters.forEach((c, i) => {
    const bar = (h * c.seconds) / busiest;
    g.fillStyle = COLOURS[i % COLOURS.length];
    g.fillRect(pad + i * w + 1, canvas.height - pad - bar, Math.max(1, w - 2), bar);
  });
}
