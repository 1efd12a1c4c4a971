// Plain SVG drawing helpers: world (x, z) is drawn at (x, -z) so z points up.

const NS = 'http://www.w3.org/2000/svg';

export function el(tag, attrs = {}, parent = null) {
  const e = document.createElementNS(NS, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (parent) parent.appendChild(e);
  return e;
}

export function clear(g) { while (g.firstChild) g.removeChild(g.firstChild); }

export const pt = (p) => `${p[0]},${-p[1]}`;

export function polyline(points, attrs, parent, closed = false) {
  const ok = points.filter((p) => p && p[0] !== null && p[1] !== null);
  return el(closed ? 'polygon' : 'polyline', { points: ok.map(pt).join(' '), ...attrs }, parent);
}

export function line(a, b, attrs, parent) {
  return el('line', { x1: a[0], y1: -a[1], x2: b[0], y2: -b[1], ...attrs }, parent);
}

export function circle(c, r, attrs, parent) {
  return el('circle', { cx: c[0], cy: -c[1], r, ...attrs }, parent);
}

export function text(p, s, size, attrs, parent) {
  const t = el('text', { x: p[0], y: -p[1], 'font-size': size, ...attrs }, parent);
  t.textContent = s;
  return t;
}

// A small line chart: series = [{name, x: [...], y: [...], color}], or points (scatter).
export function chart(svg, series, { xlabel = '', ylabel = '', scatter = false } = {}) {
  clear(svg);
  const W = 360; const H = 170; const L = 46; const B = 28; const T = 8; const R = 8;
  svg.setAttribute('viewBox', `0 0 ${W} ${H}`);
  const xs = series.flatMap((s) => s.x).filter(Number.isFinite);
  const ys = series.flatMap((s) => s.y).filter(Number.isFinite);
  if (!xs.length || !ys.length) return;
  let [x0, x1] = [Math.min(...xs), Math.max(...xs)];
  let [y0, y1] = [Math.min(...ys), Math.max(...ys)];
  if (x1 === x0) x1 = x0 + 1;
  if (y1 === y0) { y0 -= 1; y1 += 1; }
  const sx = (x) => L + (x - x0) / (x1 - x0) * (W - L - R);
  const sy = (y) => H - B - (y - y0) / (y1 - y0) * (H - B - T);
  const ax = el('g', { class: 'axis' }, svg);
  el('rect', { x: L, y: T, width: W - L - R, height: H - B - T, class: 'frame' }, ax);
  for (const [v, anchor, x, y] of [[y0, 'end', L - 3, sy(y0)], [y1, 'end', L - 3, sy(y1) + 8],
    [x0, 'start', L, H - B + 11], [x1, 'end', W - R, H - B + 11]]) {
    const t = el('text', { x, y, 'text-anchor': anchor }, ax);
    t.textContent = Math.abs(v) >= 100 ? v.toFixed(0) : v.toPrecision(3);
  }
  if (y0 < 0 && y1 > 0) el('line', { x1: L, x2: W - R, y1: sy(0), y2: sy(0), class: 'zero' }, ax);
  el('text', { x: (W + L) / 2, y: H - 4, 'text-anchor': 'middle' }, ax).textContent = xlabel;
  el('text', { x: 2, y: T + 8 }, ax).textContent = ylabel;
  series.forEach((s, k) => {
    if (scatter) {
      const g = el('g', { fill: s.color }, svg);
      s.x.forEach((x, i) => {
        if (Number.isFinite(x) && Number.isFinite(s.y[i])) el('circle', { cx: sx(x), cy: sy(s.y[i]), r: 1.6 }, g);
      });
    } else {
      const p = s.x.map((x, i) => (Number.isFinite(x) && Number.isFinite(s.y[i]) ? `${sx(x)},${sy(s.y[i])}` : null))
        .filter((v) => v).join(' ');
      el('polyline', { points: p, fill: 'none', stroke: s.color, 'stroke-width': 1.3 }, svg);
    }
    const lg = el('text', { x: W - R - 4, y: T + 10 + 10 * k, 'text-anchor': 'end', fill: s.color }, svg);
    lg.textContent = s.name;
  });
}

export const COLORS = ['#d62728', '#2ca02c', '#1f77b4', '#9467bd', '#ff7f0e', '#8c564b'];
