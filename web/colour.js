// [r, g, b] in 0..1 as "#rrggbb", for colour inputs.
export const toHex = (rgb) => '#' + rgb.map((c) => Math.round(c * 255).toString(16).padStart(2, '0')).join('');
