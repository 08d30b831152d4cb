// Meshes and the box: "Load mesh" reads an OBJ, PLY or STL file and sends
// it whole ("load-mesh", the bytes in base64) with the colour and opacity
// chosen beside it; each loaded mesh gets a row to recolour or remove it;
// the box checkbox shows the volume's outline.
import { toHex } from './colour.js';

const $ = (id) => document.getElementById(id);

// The file's bytes as base64, without the data-URL prefix.
function base64Of(file) {
  return new Promise((resolve, reject) => {
    const reader = new FileReader();
    reader.onload = () => resolve(String(reader.result).replace(/^data:[^,]*,/, ''));
    reader.onerror = () => reject(reader.error);
    reader.readAsDataURL(file);
  });
}

export class GeometryPanel {
  // request(message): sends a message the server acknowledges; set(fields):
  // a "set"; showError(text).
  constructor({ request, set, showError }) {
    this.request = request;
    this.set = set;
    this.showError = showError;
    this.maxBytes = Infinity;
    $('mesh-load').addEventListener('change', (e) => this.load(e.target));
    $('box').addEventListener('change', () => this.set({ box: $('box').checked }));
  }

  setUp(info) { this.maxBytes = info.limits.mesh_bytes; }

  async load(input) {
    const file = input.files[0];
    input.value = '';
    if (!file) return;
    if (file.size > this.maxBytes) {
      this.showError(`${file.name}: ${file.size} bytes, more than the server takes (${this.maxBytes})`);
      return;
    }
    $('mesh-status').textContent = `sending ${file.name}…`;
    try {
      const data = await base64Of(file);
      this.request({
        type: 'load-mesh', name: file.name, data,
        color: $('mesh-color').value, opacity: Number($('mesh-opacity').value),
      });
    } catch (e) {
      this.showError(`${file.name}: cannot be read (${e})`);
    }
  }

  // The server's answer to a load: how many triangles it kept (null: refused,
  // the error says why).
  loaded(mesh) {
    if (!mesh) { $('mesh-status').textContent = ''; return; }
    const { name, triangles, dropped } = mesh;
    $('mesh-status').textContent =
      `${name}: ${triangles} triangles${dropped ? `, ${dropped} degenerate ones left out` : ''}`;
  }

  show(settings) {
    $('box').checked = settings.box;
    const list = $('meshes');
    if (list.contains(document.activeElement)) return;  // not while the user edits a row
    list.innerHTML = '';
    settings.meshes.forEach((mesh, index) => {
      const row = document.createElement('div');
      row.className = 'mesh';
      row.innerHTML = `<span class="mesh-name"></span>
        <input type="color" class="mesh-color" value="${toHex(mesh.color)}">
        <input type="range" class="mesh-opacity" min="0" max="1" step="0.05" value="${mesh.opacity}">
        <button type="button" class="mesh-remove" title="remove">×</button>`;
      const label = row.querySelector('.mesh-name');
      label.textContent = mesh.name;
      label.title = `${mesh.triangles} triangles`;
      const style = () => this.set({ mesh_style: {
        index, color: row.querySelector('.mesh-color').value, opacity: Number(row.querySelector('.mesh-opacity').value),
      } });
      row.querySelectorAll('input').forEach((input) => input.addEventListener('change', style));
      row.querySelector('.mesh-remove').addEventListener('click', () => this.set({ remove_mesh: index }));
      list.append(row);
    });
  }
}
