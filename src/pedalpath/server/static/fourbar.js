// The Four-bar panel: adjustable four-bar synthesis (Vilas & Ghosal) as a job; the errors
// per stage and the mechanism animated through every path.

import { cancelJob, getJson, postForText, runJob, saveBlob } from './api.js';
import { circle, clear, COLORS, el, line, polyline } from './draw.js';

const $ = (id) => document.getElementById(id);
const f = (v, d = 2) => (v === null || v === undefined ? '–' : Number(v).toFixed(d));

export function initFourbar({ currentPath, setResult }) {
  let base = null;   // the example design the stages come from
  let paths = [];
  let current = null;
  let anim = null;

  function renderPaths() {
    const box = $('fb-paths');
    box.textContent = '';
    paths.forEach((p, i) => {
      const row = document.createElement('div');
      row.className = 'fbpath';
      row.append(`${i + 1}. ${p.name || `path ${i + 1}`}${p.shape ? ` (${p.shape})` : ` (${(p.points || []).length} points)`} `);
      const rm = Object.assign(document.createElement('button'), { textContent: 'remove' });
      rm.addEventListener('click', () => { paths.splice(i, 1); renderPaths(); });
      row.appendChild(rm);
      box.appendChild(row);
    });
  }

  function setPaths(design) {
    base = structuredClone(design);
    paths = structuredClone(design.paths || []);
    renderPaths();
  }

  function synthDesign() {
    const cells = parseInt($('fb-cells').value, 10);
    const doc = structuredClone(base || {});
    delete doc.paper;
    doc.title = doc.title || 'pedalpath designer four-bar';
    doc.length_unit = doc.length_unit || 'cm';
    doc.adjustment = $('fb-adjust').value;
    doc.paths = structuredClone(paths);
    doc.stage1 = { ...(doc.stage1 || {}), cells: [cells, cells] };
    doc.stage2 = { ...(doc.stage2 || {}) };
    if (cells < 40) { doc.stage2.l3_cells = 4; doc.stage2.beta_cells = 2; }
    const mu = parseFloat($('fb-mu').value);
    if (Number.isFinite(mu) && mu > 0) doc.stage2.min_transmission_angle_deg = mu;
    else delete doc.stage2.min_transmission_angle_deg;
    return doc;
  }

  function render(job) {
    const box = $('synth-result');
    if (job.state !== 'done') { box.className = 'result failed'; box.textContent = `${job.state}: ${job.error || ''}`; return; }
    const r = job.result;
    box.className = 'result done';
    const u = r.length_unit;
    const rows = r.paths.map((p, i) => {
      const s2 = r.stage2.paths[i];
      return `<tr><td>${p.name}</td><td>${f(s2.e_max)}</td><td>${f(s2.e_path)}</td><td>${f(p.e_max)}</td><td>${f(p.e_path)}</td><td>${f(p.transmission_angle_min_deg, 1)}</td></tr>`;
    }).join('');
    box.innerHTML = `<p class="summary">adjustment ${r.adjustment}; E<sub>total</sub> ${f(r.e_total)} ${u}
      (Stage II ${f(r.stage2.e_total)} ${u}); Stage I candidates ${r.stage1.candidates} at ${r.stage1.pivots} pivots</p>
      <table><tr><th>path</th><th>Stage II e<sub>max</sub></th><th>Stage II e<sub>path</sub></th><th>final e<sub>max</sub></th><th>final e<sub>path</sub></th><th>min μ [deg]</th></tr>${rows}</table>
      <p class="muted">errors in ${u} (Vilas &amp; Ghosal eqs. (30)-(31))</p>`;
    if (job.extras) animateMechanism(job.extras);
  }

  function animateMechanism(x) {
    const svg = $('fourbar');
    const all = [...x.paths.flat(), ...x.mechanisms.flatMap((m) => [m.A, m.D, ...m.B, ...m.C, ...m.P])]
      .filter((p) => p && p[0] !== null && p[1] !== null);
    const xs = all.map((p) => p[0]); const ys = all.map((p) => p[1]);
    const pad = 0.05 * (Math.max(...xs) - Math.min(...xs));
    svg.setAttribute('viewBox', `${Math.min(...xs) - pad} ${-Math.max(...ys) - pad} ${Math.max(...xs) - Math.min(...xs) + 2 * pad} ${Math.max(...ys) - Math.min(...ys) + 2 * pad}`);
    const size = Math.max(...xs) - Math.min(...xs);
    if (anim) cancelAnimationFrame(anim);
    const step = (t) => {
      clear(svg);
      const n = x.mechanisms[0].B.length;
      const j = Math.floor(t / (45 * n)) % x.mechanisms.length;  // one crank turn per path
      const k = Math.floor(t / 45) % n;
      x.paths.forEach((p, i) => polyline(p, { class: 'target', stroke: COLORS[i % 6] }, svg, true));
      const m = x.mechanisms[j];
      polyline(m.P, { class: 'coupler', stroke: COLORS[j % 6] }, svg, true);
      const [B, C, P] = [m.B[k], m.C[k], m.P[k]];
      if (B[0] !== null && C[0] !== null) {
        line(m.A, B, { class: 'link' }, svg); line(B, C, { class: 'link' }, svg);
        line(C, m.D, { class: 'link' }, svg);
        polyline([B, C, P], { class: 'coupler-body' }, svg, true);
        for (const q of [m.A, m.D, B, C]) circle(q, size / 120, { class: 'joint' }, svg);
        circle(P, size / 90, { class: 'pedal' }, svg);
      }
      el('text', { x: Math.min(...xs), y: -Math.max(...ys), 'font-size': size / 30 }, svg).textContent = `path ${j + 1}`;
      anim = requestAnimationFrame(step);
    };
    anim = requestAnimationFrame(step);
  }

  $('fb-add-current').addEventListener('click', () => {
    const p = structuredClone(currentPath());
    paths.push({ ...p, name: p.name || `path ${paths.length + 1}` });
    renderPaths();
  });
  $('fb-reset').addEventListener('click', async () => setPaths((await getJson('/api/examples/vilas_example1')).design));
  $('run-synth').addEventListener('click', async () => {
    $('run-synth').disabled = true; $('cancel-synth').disabled = false;
    $('synth-progress').value = 0;
    $('synth-result').textContent = 'queued…';
    try {
      const job = await runJob('synth', synthDesign(),
        (p, stage, st) => { $('synth-progress').value = p; $('synth-result').textContent = `${st} ${stage} ${(100 * p).toFixed(0)} %`; },
        (id) => { current = id; });
      render(job);
      if (job.result) setResult(job.result);
    } catch (e) {
      $('synth-result').className = 'result failed';
      $('synth-result').textContent = `invalid — ${e.message}`;
    }
    current = null;
    $('run-synth').disabled = false; $('cancel-synth').disabled = true;
  });
  $('cancel-synth').addEventListener('click', () => { if (current) cancelJob(current); });
  $('download-synth-toml').addEventListener('click', async () => {
    try {
      const r = await postForText('/api/design/toml', { kind: 'synth', design: synthDesign() });
      saveBlob(await r.blob(), 'fourbar.toml');
    } catch (e) { $('synth-result').textContent = `invalid — ${e.message}`; }
  });
  getJson('/api/examples/vilas_example1').then((ex) => setPaths(ex.design)).catch(() => {});
  return { setPaths };
}
