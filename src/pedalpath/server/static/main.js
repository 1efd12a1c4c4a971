// The designer page: path editor, live robot check, animation, and the panels.

import { getJson, parseToml, postForText, postJson, saveBlob } from './api.js';
import { chart, COLORS } from './draw.js';
import { Editor } from './editor.js';
import { robotDesign, SHAPES, setKey, getKey, shapeTable } from './presets.js';
import { initSimulate } from './simulate.js';
import { initFourbar } from './fourbar.js';

const $ = (id) => document.getElementById(id);
const state = { doc: null, history: [], hi: -1, check: null, motion: null, lastResult: null, fit: true };
// Hooks for the tests and benchmarks (verdict renders counted; time of the last one).
window.pp = { verdicts: 0, lastVerdictAt: 0, state };
const live = { busy: false, again: false, kbusy: false, kagain: false };
window.pp.live = live;

const editor = new Editor($('editor'), { onDrag: dragged, onSelect: () => {} });

// ------------------------------------------------------------------ history (undo / redo)
function record() {
  const snap = JSON.stringify(state.doc.path);
  if (state.history[state.hi] === snap) return;
  state.history = state.history.slice(0, state.hi + 1);
  state.history.push(snap);
  if (state.history.length > 200) state.history.shift();
  state.hi = state.history.length - 1;
}

function restore(step) {
  const i = state.hi + step;
  if (i < 0 || i >= state.history.length) return;
  state.hi = i;
  state.doc.path = JSON.parse(state.history[i]);
  pathChanged();
}

// -------------------------------------------------------------------------- the path
function pathChanged() {
  renderParams();
  if (state.doc.path.points) editor.setPoints(state.doc.path.points);
  requestCheck();
}

function toPoints(points) {
  const name = state.doc.path.name || 'edited path';
  state.doc.path = { name, points: points.map((p) => [+p[0].toFixed(3), +p[1].toFixed(3)]) };
}

function dragged(points, phase) {
  const wasShape = !!state.doc.path.shape;
  toPoints(points);
  if (wasShape) renderParams();
  if (phase === 'end') record();
  requestCheck();
}

function renderParams() {
  const box = $('params');
  const p = state.doc.path;
  // keep the drawing where it is when the sliders give way to the points line (a drag must
  // not move the editor under the pointer)
  box.style.minHeight = p.shape ? '' : `${box.offsetHeight}px`;
  box.textContent = '';
  if (!p.shape || !SHAPES[p.shape]) {
    const n = p.points ? p.points.length : 0;
    box.textContent = `${n} points (edited). Drag a point; select one to add or delete after it.`;
    return;
  }
  for (const [key, s] of Object.entries(SHAPES[p.shape].sliders)) {
    if (getKey(p, key) === undefined) continue;
    const label = document.createElement('label');
    const out = document.createElement('output');
    const input = Object.assign(document.createElement('input'), {
      type: 'range', min: s.min, max: s.max, step: s.step, value: getKey(p, key),
    });
    out.textContent = getKey(p, key);
    input.addEventListener('input', () => {
      const v = key === 'n' ? parseInt(input.value, 10) : parseFloat(input.value);
      setKey(state.doc.path, key, v);
      out.textContent = v;
      requestCheck();
    });
    input.addEventListener('change', record);
    label.append(`${s.label} `, input, out);
    box.appendChild(label);
  }
}

// ------------------------------------------------------- live check (latest request wins)
function requestCheck() {
  if (live.busy) { live.again = true; } else { runCheck(); }
  if (live.kbusy) { live.kagain = true; } else { runMotion(); }
}

async function runCheck() {
  live.busy = true; live.again = false;
  const design = structuredClone(state.doc);
  try {
    showCheck(await postJson('/api/robot/check', { design }), null);
  } catch (e) {
    showCheck(null, e);
  }
  live.busy = false;
  if (live.again) runCheck();
}

async function runMotion() {
  live.kbusy = true; live.kagain = false;
  const design = structuredClone(state.doc);
  try {
    showMotion(await postJson('/api/robot/kinematics', { design, frames: 90 }), null);
  } catch (e) {
    showMotion(null, e);
  }
  live.kbusy = false;
  if (live.kagain) runMotion();
}

const f1 = (v, d = 1) => (v === null || v === undefined ? '–' : Number(v).toFixed(d));

function showCheck(r, err) {
  const v = $('verdict');
  const probs = $('problems');
  probs.textContent = '';
  const addProblem = (s) => { const li = document.createElement('li'); li.textContent = s; probs.appendChild(li); };
  if (err) {
    v.className = 'verdict invalid';
    v.textContent = err.status === 422 ? `invalid — ${err.message}` : `error — ${err.message}`;
    addProblem(err.field ? `${err.message} [${err.field}]` : err.message);
    highlightOutOfReach();
    markDimensionsStale();
  } else {
    state.check = r;
    state.lastResult = r;
    v.className = `verdict ${r.valid ? 'valid' : 'invalid'}`;
    v.textContent = r.valid
      ? `valid — contacts ≥ ${f1(r.min_contact_separation_deg)}° apart, Fourier order ${r.fourier.order} (${f1(r.fourier.max_pedal_error_mm, 3)} mm)`
      : `invalid — ${r.problems[0] || 'see the problems'}`;
    r.problems.forEach(addProblem);
    showDimensions(r);
  }
  window.pp.verdicts += 1;
  window.pp.lastVerdictAt = performance.now();
}

function highlightOutOfReach() {  // a 422 path: mark the points the A-frame cannot reach
  const dims = state.check && state.check.dimensions;
  const pts = state.doc.path.points || editor.points;
  if (!dims || !pts) { editor.setBad([]); return; }
  const [lo, hi] = dims.pantograph.height_limits;
  editor.setBad(pts.map((p, i) => ((p[1] <= lo || p[1] > hi) ? i : -1)).filter((i) => i >= 0));
}

function markDimensionsStale() {  // a refused design: the table is the last good one's
  const box = $('dimensions');
  if (!box.querySelector('table') || box.classList.contains('stale')) return;
  box.classList.add('stale');
  const p = document.createElement('p');
  p.className = 'muted';
  p.textContent = 'from the last design the server accepted';
  box.prepend(p);
}

function showDimensions(r) {
  const d = r.dimensions;
  const box = $('dimensions');
  box.classList.remove('stale');
  if (!d) {  // no crank arms fit this path (DeJong sec. 5.4.1): say why, show none
    const p = document.createElement('p');
    p.textContent = 'no crank arms fit this path (the problems above say why)';
    box.replaceChildren(p);
    return;
  }
  const u = d.length_unit;
  const rows = [
    ['', 'radius', 'rod', 'L/r', 'pivot', 'stroke'],
    ...['crank1', 'crank2'].map((c) => [c.replace('crank', 'crank '), `${f1(d[c].radius, 2)}`,
      `${f1(d[c].rod_length, 2)}`, f1(d[c].rod_ratio, 2), `(${f1(d[c].pivot[0])}, ${f1(d[c].pivot[1])})`,
      `${f1(d[c].stroke[0])}..${f1(d[c].stroke[1])}`]),
  ];
  const ai = r.apparent_inertia_ratio;
  const t = rows.map((row, i) => `<tr>${row.map((c) => (i ? `<td>${c}</td>` : `<th>${c}</th>`)).join('')}</tr>`).join('');
  box.innerHTML = `<table>${t}</table>
    <p>lengths in ${u}; crank arms ${d.dimensioned ? 'dimensioned for the path (sec. 5.4.1)' : 'as given'};
    A-frame links ${f1(d.pantograph.link_length, 1)} ${u}, pedal height ${f1(d.pantograph.height_limits[0])}..${f1(d.pantograph.height_limits[1])} ${u}</p>
    <p>Fourier order ${r.fourier.order ?? '–'} (${r.fourier.n_coefficients ?? '–'} coefficients, ${f1(r.fourier.max_pedal_error_mm, 3)} mm ≤ ${f1(r.fourier.tolerance_mm, 2)} mm);
    phase range ${f1(r.phase_range_deg)}°; torus unreachable ${f1(100 * r.torus_unreachable_fraction)} %</p>
    <p>apparent inertia m<sub>app</sub>/I<sub>3</sub> (eq. 4): min ${f1(ai.min)}, max ${f1(ai.max)}, mean ${f1(ai.mean)} 1/m²</p>
    <ol class="contacts">${r.boundary_contacts.map((n, i) => `<li>${n}: θ3 = ${f1(r.boundary_contacts_theta3_deg[i])}°</li>`).join('')}</ol>`;
}

function showMotion(k, err) {
  if (err) {
    state.motion = null;
    editor.drawDevice(null, 0);
    editor.drawContacts(null);
    $('inertia').replaceChildren();  // the last design's curve is not this one's
    if (err.status === 422) highlightOutOfReach();
    return;
  }
  state.motion = k;
  if (state.doc.path.shape && !editor.drag) editor.setPoints(k.path);
  editor.setBad(k.unreachable);
  editor.drawContacts(k.contacts);
  if (state.fit && k.frames) {
    const all = [...k.path, ...['O1', 'O2'].map((n) => k.frames[n]),
      ...['B1', 'B2', 'S1', 'S2', 'apex', 'pedal'].flatMap((n) => k.frames[n])]
      .filter((p) => p[0] !== null && p[1] !== null);
    const xs = all.map((p) => p[0]); const zs = all.map((p) => p[1]);
    editor.setView([Math.min(...xs), Math.max(...xs), Math.min(...zs, k.rail_z), Math.max(...zs)]);
    editor.drawPath();
    state.fit = false;
  }
  if (k.inertia) {
    const pairs = k.inertia.theta3_deg.map((x, i) => [x, k.inertia.ratio[i]]).sort((a, b) => a[0] - b[0]);
    chart($('inertia'), [{ name: 'm_app / I3 [1/m²]', x: pairs.map((p) => p[0]), y: pairs.map((p) => p[1]), color: COLORS[2] }],
      { xlabel: 'θ3 [deg]', ylabel: '1/m²' });
  }
}

// -------------------------------------------------------------------------- animation
let playing = true;
function animate(t) {
  const m = state.motion;
  if (playing && m && m.frames) editor.drawDevice(m, Math.floor(t / 45) % m.frames.pedal.length);
  requestAnimationFrame(animate);
}

// ---------------------------------------------------------------------------- presets
async function loadPreset(value) {
  const [kind, name] = value.split(':');
  if (kind === 'shape') {
    state.doc = robotDesign(shapeTable(name, SHAPES[name].defaults));
  } else {
    const ex = await getJson(`/api/examples/${encodeURIComponent(name)}`);
    if (ex.kind === 'synth') { fourbar.setPaths(ex.design); return; }
    if (!ex.design.path) return;
    state.doc = ex.design;
  }
  state.fit = true;
  record();
  pathChanged();
}

async function initPresets() {
  const sel = $('preset');
  for (const [k, s] of Object.entries(SHAPES)) sel.add(new Option(s.title, `shape:${k}`));
  try {
    for (const e of await getJson('/api/examples')) {
      if (e.kind !== 'synth') sel.add(new Option(`example: ${e.title}`, `example:${e.name}`));
    }
  } catch (e) { /* the examples are optional */ }
  sel.addEventListener('change', () => loadPreset(sel.value));
}

// ------------------------------------------------------------------------------ imports
async function importFile(file) {
  const text = await file.text();
  if (/\.csv$/i.test(file.name)) {
    const pts = text.split(/\r?\n/).map((l) => l.split(/[,;\s]+/).filter((c) => c).map(Number))
      .filter((r) => r.length >= 2 && r.every(Number.isFinite)).map((r) => [r[0], r[1]]);
    if (pts.length < 5) { showCheck(null, { status: 422, message: `${file.name}: ${pts.length} points; expected at least 5 rows x, z`, field: 'csv' }); return; }
    state.doc.path = { name: file.name.replace(/\.csv$/i, ''), points: pts };
  } else {
    try {
      const parsed = await parseToml(text);
      if (parsed.kind === 'synth') { fourbar.setPaths(parsed.design); return; }
      state.doc = parsed.design;
    } catch (e) { showCheck(null, e); return; }
  }
  state.fit = true;
  record();
  pathChanged();
}

// ---------------------------------------------------------------------------- downloads
function designKind() {
  return state.doc.user || state.doc.simulation || state.doc.controller ? 'robot_simulate' : 'robot_check';
}

async function download(kind) {
  try {
    if (kind === 'toml') {
      const r = await postForText('/api/design/toml', { kind: designKind(), design: state.doc });
      saveBlob(await r.blob(), 'design.toml');
    } else if (kind === 'json') {
      saveBlob(new Blob([JSON.stringify(state.lastResult, null, 2)], { type: 'application/json' }), 'result.json');
    } else {
      const r = await postForText('/api/robot/export', { design: state.doc, format: kind });
      saveBlob(await r.blob(), `robot.${kind}`);
    }
  } catch (e) { showCheck(null, e); }
}

// -------------------------------------------------------------------------------- wiring
function wire() {
  $('undo').addEventListener('click', () => restore(-1));
  $('redo').addEventListener('click', () => restore(+1));
  document.addEventListener('keydown', (ev) => {
    if (!(ev.ctrlKey || ev.metaKey) || ev.target.tagName === 'INPUT') return;
    if (ev.key === 'z') { ev.preventDefault(); restore(-1); }
    if (ev.key === 'y') { ev.preventDefault(); restore(+1); }
  });
  $('add-point').addEventListener('click', () => {
    const pts = editor.points; const i = editor.selected; const j = (i + 1) % pts.length;
    pts.splice(i + 1, 0, [(pts[i][0] + pts[j][0]) / 2, (pts[i][1] + pts[j][1]) / 2]);
    editor.selected = i + 1;
    toPoints(pts); record(); pathChanged();
  });
  $('delete-point').addEventListener('click', () => {
    const pts = editor.points;
    if (pts.length <= 5) return;
    pts.splice(editor.selected, 1);
    toPoints(pts); record(); pathChanged();
  });
  $('snap').addEventListener('change', (ev) => { editor.snap = ev.target.checked; });
  $('grid').addEventListener('change', (ev) => { editor.grid = parseFloat(ev.target.value); });
  $('import').addEventListener('change', (ev) => { if (ev.target.files[0]) importFile(ev.target.files[0]); });
  $('play').addEventListener('click', () => { playing = !playing; $('play').textContent = playing ? 'Pause' : 'Play'; });
  for (const k of ['toml', 'dxf', 'svg', 'csv', 'json']) $(`download-${k}`).addEventListener('click', () => download(k));
}

const fourbar = initFourbar({ currentPath: () => state.doc.path, setResult: (r) => { state.lastResult = r; } });
initSimulate({ design: () => state.doc, setResult: (r) => { state.lastResult = r; } });

async function start() {
  wire();
  try { $('version').textContent = `v${(await getJson('/api/health')).version}`; } catch (e) { /* offline */ }
  await initPresets();
  $('units').textContent = 'units: cm (x fore-aft, the user faces -x; z up from the rail)';
  state.doc = robotDesign(shapeTable('ellipse', SHAPES.ellipse.defaults), 'DeJong et al. 2011 cyclic robot, 50 x 22 cm elliptical path');
  state.doc.path.name = 'elliptical trainer';
  record();
  pathChanged();
  requestAnimationFrame(animate);
}

start();
