// The explorer page: controls → state (dotted config keys) → /api/render → #frame.
// While a control or the camera moves, each input asks for a preview at a reduced
// resolution (adaptPreview); as soon as its render is done and no newer input came,
// the full frame is asked for. Each input aborts the requests before it (the server
// stops that render between tiles), and a response is drawn only when it belongs to
// the newest input (a preview never after its own full frame), so no frame older than
// the latest input is ever shown after it. The weight neighbourhood follows once the
// view has rested THUMB_REST ms.
// Full frames ask to be recomposited: while only weights move, the server composites
// them from the runs it recorded (X-Ibatm-Recomposited names the measures recorded),
// in milliseconds and within 1e-6 of the render, so such moves skip the preview. Such a
// frame is followed, once the view has rested REST ms, by the exact one ('exact'); an
// exact ibatm frame, once the view has rested, is recorded (/api/record) for the next
// weight move, and then come the thumbnails.
'use strict';

// A preview divides width and height by ibatm.previewDivisor, adapted (adaptPreview)
// within [PREVIEW_MIN, PREVIEW_MAX] so that it renders in about PREVIEW_MS.
const PREVIEW_MIN = 2, PREVIEW_MAX = 8, PREVIEW_MS = 15;
const THUMB_REST = 300, REST = 300;
const token = new URLSearchParams(location.search).get('token') || '';
const headers = Object.assign({'Content-Type': 'application/json'}, token ? {'X-Ibatm-Token': token} : {});
const $ = (id) => document.getElementById(id);

// For scripts and tests: what happened, measured with performance.now().
const ibatm = window.ibatm = {timings: [], frames: 0, fullFrames: 0, seq: 0, shown: -1, ready: false, state: null,
  previewDivisor: 4};

let info = null;
let state = {};          // dotted key → value, every key the page controls
const inputTime = [];    // performance.now() of each input, by sequence number
let frameRequests = [];  // AbortControllers of the newest input's frames in flight
let fullDrawn = 0;       // the input whose full frame was drawn last
let thumbRequest = null;
let thumbTimer = 0;      // the neighbourhood waits until the view rests (THUMB_REST ms)
let exactTimer = 0;      // so does the exact frame after a recomposited one (REST ms)
let recorded = null;     // {base, measures} of the last recomposited full frame

// --- scales: a slider position in [0, 1000] ↔ a value ----------------------------------
const linear = (lo, hi) => ({
  toValue: (p) => lo + (hi - lo) * p / 1000,
  toPos: (v) => Math.round(1000 * (v - lo) / (hi - lo)),
});
// Logarithmic from lo to hi; with zero = true, position 0 is the value 0.
const logScale = (lo, hi, zero) => ({
  toValue: (p) => (zero && p <= 0) ? 0 : lo * Math.pow(hi / lo, zero ? (p - 1) / 999 : p / 1000),
  toPos: (v) => (zero && v <= 0) ? 0 : Math.round((zero ? 1 : 0) +
      (zero ? 999 : 1000) * Math.log(Math.max(v, lo) / lo) / Math.log(hi / lo)),
});
const round = (v) => Number(v.toPrecision(4));

// --- state ↔ URL --------------------------------------------------------------------
function encodeState() {
  const q = new URLSearchParams();
  for (const [k, v] of Object.entries(state)) q.set(k, JSON.stringify(v));
  return q.toString();
}
function decodeHash() {
  const out = {};
  for (const [k, v] of new URLSearchParams(location.hash.slice(1))) {
    try { out[k] = JSON.parse(v); } catch (e) { out[k] = v; }
  }
  return out;
}
function writeUrl() { history.replaceState(null, '', location.pathname + location.search + '#' + encodeState()); }

// --- controls -------------------------------------------------------------------------
const rows = [];  // {key, index, scale, input, output} of every slider

function slider(parent, label, key, scale, index) {
  const row = document.createElement('div');
  row.className = 'row';
  const id = 'c' + rows.length;
  row.innerHTML = `<label for="${id}" title="${key}">${label}</label>` +
    `<input type="range" id="${id}" min="0" max="1000" step="1"><output></output>`;
  const input = row.querySelector('input');
  input.dataset.key = key;
  if (index !== undefined) input.dataset.index = String(index);
  const r = {key, index, scale, input, output: row.querySelector('output'), row};
  input.addEventListener('input', () => {
    let v = round(scale.toValue(Number(input.value)));
    if (index === undefined) {
      state[key] = v;
    } else {  // a [low, high] pair: the other end moves along so that low ≤ high
      const pair = state[key].slice();
      pair[index] = v;
      if (pair[0] > pair[1]) pair[1 - index] = v;
      state[key] = pair;
    }
    changed();
  });
  rows.push(r);
  parent.appendChild(row);
  return r;
}

function heading(parent, text) {
  const h = document.createElement('h3');
  h.textContent = text;
  parent.appendChild(h);
}

function buildControls() {
  const c = $('controls');
  heading(c, 'Compositing');
  const modeRow = document.createElement('div');
  modeRow.className = 'row';
  modeRow.innerHTML = '<label for="mode">mode</label><select id="mode" data-key="compositing.mode"></select><span></span>';
  const select = modeRow.querySelector('select');
  for (const m of info.modes) select.add(new Option(m, m));
  select.addEventListener('change', () => { state['compositing.mode'] = select.value; changed(); });
  c.appendChild(modeRow);
  slider(c, 'γ (mida)', 'compositing.gamma', linear(-1, 1));
  heading(c, 'Importance weights');
  for (const m of info.measures) {
    if (!m.available) continue;
    const scale = m.scale === 'log' ? logScale(m.min, m.max, true) : linear(m.min, m.max);
    slider(c, m.name, 'compositing.weights.' + m.name, scale).row.title = m.description;
  }
  heading(c, 'Transfer function');
  slider(c, 'opacity scale', 'transfer_function.opacity_scale', logScale(0.001, 10, true));
  slider(c, 'intensity low', 'transfer_function.thresholds.intensity', linear(0, 1), 0);
  slider(c, 'intensity high', 'transfer_function.thresholds.intensity', linear(0, 1), 1);
  slider(c, 'gradient low', 'transfer_function.thresholds.gradient', linear(0, 1), 0);
  slider(c, 'gradient high', 'transfer_function.thresholds.gradient', linear(0, 1), 1);
  const shadeRow = document.createElement('div');
  shadeRow.className = 'row';
  shadeRow.innerHTML = '<label for="shading">shading</label><input type="checkbox" id="shading" data-key="shading.enabled"><span></span>';
  shadeRow.querySelector('input').addEventListener('change', (e) => { state['shading.enabled'] = e.target.checked; changed(); });
  c.appendChild(shadeRow);
  slider(c, 'step', 'sampling.step', logScale(0.125, 4, false));
  heading(c, 'Tone map');
  slider(c, 'brightness', 'tonemap.brightness', logScale(0.01, 100, false));
  slider(c, 'contrast', 'tonemap.contrast', linear(0, 4));
  slider(c, 'gamma', 'tonemap.gamma', logScale(0.1, 10, false));
  heading(c, 'Camera');
  slider(c, 'azimuth', 'camera.azimuth', linear(-180, 180));
  slider(c, 'elevation', 'camera.elevation', linear(-90, 90));
  slider(c, 'zoom', 'camera.zoom', logScale(0.1, 20, false));
}

function showControls() {
  for (const r of rows) {
    const v = r.index === undefined ? state[r.key] : state[r.key][r.index];
    r.input.value = String(r.scale.toPos(v));
    r.output.textContent = String(round(v));
  }
  $('mode').value = state['compositing.mode'];
  $('shading').checked = !!state['shading.enabled'];
  const weighted = state['compositing.mode'] === 'ibatm';
  for (const r of rows) if (r.key.startsWith('compositing.weights.')) r.row.classList.toggle('off', !weighted);
}

// The keys the page controls, from the base config, then the URL's.
function initialState() {
  const b = info.base;
  const s = {'camera.type': 'orbit'};
  const keys = ['compositing.mode', 'compositing.gamma', 'transfer_function.opacity_scale',
    'transfer_function.thresholds.intensity', 'transfer_function.thresholds.gradient', 'shading.enabled',
    'sampling.step', 'tonemap.brightness', 'tonemap.contrast', 'tonemap.gamma', 'camera.azimuth',
    'camera.elevation', 'camera.zoom'];
  for (const k of keys) s[k] = b[k];
  for (const m of info.measures) if (m.available) s['compositing.weights.' + m.name] = b['compositing.weights.' + m.name] || 0;
  return Object.assign(s, decodeHash());
}

// --- rendering ------------------------------------------------------------------------
// The state but for what a recomposited frame may change: weights and tone map.
function walkKey() {
  return JSON.stringify(Object.entries(state).filter(([k]) =>
    !k.startsWith('compositing.weights.') && !k.startsWith('tonemap.')).sort());
}
// True when the server can composite this state from its recorded runs.
function recomposable() {
  if (!recorded || walkKey() !== recorded.base) return false;
  return Object.entries(state).every(([k, v]) =>
    !k.startsWith('compositing.weights.') || !v || recorded.measures.includes(k.slice(20)));
}

function changed() {
  const seq = ++ibatm.seq;
  inputTime[seq] = performance.now();
  for (const ctl of frameRequests) ctl.abort();
  frameRequests = [];
  if (thumbRequest) thumbRequest.abort();
  clearTimeout(thumbTimer);
  clearTimeout(exactTimer);
  // first: the controls and the URL follow while it renders
  requestFrame(seq, recomposable() ? 1 : ibatm.previewDivisor);
  showControls();
  writeUrl();
}

// The preview's divisor follows its render time: one step up while it takes longer
// than PREVIEW_MS, one down while the next smaller divisor would still fit (the time
// of a frame goes roughly with divisor^-1.5 here: rays further apart miss the cache more).
function adaptPreview(renderMs) {
  const d = ibatm.previewDivisor;
  if (renderMs > PREVIEW_MS && d < PREVIEW_MAX) ibatm.previewDivisor = d + 1;
  else if (d > PREVIEW_MIN && renderMs * Math.pow(d / (d - 1), 1.5) < 0.8 * PREVIEW_MS) ibatm.previewDivisor = d - 1;
}

function requestFrame(seq, preview, exact) {
  const ctl = new AbortController();
  frameRequests.push(ctl);
  // Where the time goes, in ms after the input: sent, answer's headers, body read, drawn.
  const parts = {sentMs: performance.now() - inputTime[seq]};
  const body = {set: state, preview, format: 'rgba', recomposite: preview === 1 && !exact};
  const base = walkKey();
  fetch('/api/render', {method: 'POST', headers, signal: ctl.signal, body: JSON.stringify(body)})
    .then(async (res) => {
      parts.headersMs = performance.now() - inputTime[seq];
      if (res.status === 204) return;  // superseded by a newer request
      if (!res.ok) { if (seq === ibatm.seq) showError((await res.json()).error); return; }
      const w = Number(res.headers.get('X-Ibatm-Width')), h = Number(res.headers.get('X-Ibatm-Height'));
      const stats = {renderMs: Number(res.headers.get('X-Ibatm-Render-Ms')),
        samples: Number(res.headers.get('X-Ibatm-Samples')), nominal: Number(res.headers.get('X-Ibatm-Samples-Nominal')),
        recomposited: res.headers.get('X-Ibatm-Recomposited')};
      const bytes = new Uint8Array(await res.arrayBuffer());
      parts.bodyMs = performance.now() - inputTime[seq];
      // The full frame is asked for once the preview's pixels are here, before they are
      // drawn: asked for as the answer began, its render took both cores while the
      // browser still read the preview (a 64² body then took ~40 ms to arrive).
      if (preview > 1 && seq === ibatm.seq) requestFrame(seq, 1);
      if (preview > 1) adaptPreview(stats.renderMs);
      // Drawn only for the newest input, and a preview never over its own full frame.
      if (seq !== ibatm.seq || (preview > 1 && fullDrawn === seq)) return;
      if (preview === 1) fullDrawn = seq;
      if (preview === 1 && !exact) recorded = stats.recomposited ? {base, measures: stats.recomposited.split(',')} : null;
      draw(bytes, w, h);
      parts.drawnMs = performance.now() - inputTime[seq];
      requestAnimationFrame(() => {
        if (seq !== ibatm.seq) return;
        const ms = performance.now() - inputTime[seq];
        const kind = preview > 1 ? 'preview' : exact ? 'exact' : 'full';
        ibatm.timings.push(Object.assign({seq, kind, ms, renderMs: stats.renderMs, width: w, height: h,
          recomposited: !!stats.recomposited}, parts));
        ibatm.frames++;
        ibatm.shown = seq;
        showStats(stats, w, h, preview);
        showError('');
        if (preview === 1) {
          if (!exact) ibatm.fullFrames++;
          ibatm.ready = true;
          // Thumbnails hold the render lock until stopped between tiles: while the view
          // still moves, they would delay its next frame. So does the exact frame.
          if (stats.recomposited) exactTimer = setTimeout(() => { if (seq === ibatm.seq) requestFrame(seq, 1, true); }, REST);
          else thumbTimer = setTimeout(() => { if (seq === ibatm.seq) requestRecord(seq); }, THUMB_REST);
        }
      });
    })
    .catch((e) => { if (e.name !== 'AbortError' && seq === ibatm.seq) showError(String(e)); });
}

const scratch = document.createElement('canvas');
// rgba: the server's RGBA8 rows, ImageData's own layout (no copy per pixel).
function draw(rgba, w, h) {
  const canvas = $('frame');
  const W = state['camera.width'] || info.base['camera.width'], H = state['camera.height'] || info.base['camera.height'];
  if (canvas.width !== W || canvas.height !== H) { canvas.width = W; canvas.height = H; }
  const target = (w === W && h === H) ? canvas : scratch;
  if (target.width !== w || target.height !== h) { target.width = w; target.height = h; }
  target.getContext('2d').putImageData(new ImageData(new Uint8ClampedArray(rgba.buffer), w, h), 0, 0);
  if (target !== canvas) {
    const c = canvas.getContext('2d');
    c.imageSmoothingEnabled = true;
    c.drawImage(scratch, 0, 0, W, H);
  }
}

function showStats(s, w, h, preview) {
  const msps = s.renderMs > 0 ? s.samples / (s.renderMs * 1e3) : 0;
  const share = s.nominal > 0 ? 100 * s.samples / s.nominal : 0;
  if (s.recomposited && !s.samples) {
    $('stats').textContent = `${w}×${h} · recomposited in ${s.renderMs.toFixed(1)} ms from the runs recorded ` +
      `(weights of ${s.recomposited.split(',').join(', ')})`;
    return;
  }
  $('stats').textContent = `${w}×${h}${preview > 1 ? ' preview' : ''} · render ${s.renderMs.toFixed(1)} ms · ` +
    `${msps.toFixed(1)} M samples/s · evaluated ${share.toFixed(1)}% of samples`;
}
function showError(text) { $('error').textContent = text || ''; }

// The frame on screen recorded for the next weight move (unless it is already), then
// the thumbnails.
function requestRecord(seq) {
  if (state['compositing.mode'] !== 'ibatm' || recomposable()) { requestNeighbourhood(seq); return; }
  const ctl = thumbRequest = new AbortController();
  const base = walkKey();
  fetch('/api/record', {method: 'POST', headers, signal: ctl.signal, body: JSON.stringify({set: state})})
    .then(async (res) => {
      if (res.status === 204 || !res.ok || seq !== ibatm.seq) return;
      const names = (await res.json()).recorded;
      if (seq !== ibatm.seq) return;
      recorded = names.length ? {base, measures: names} : null;
      ibatm.recorded = {seq, measures: names};
      requestNeighbourhood(seq);
    })
    .catch((e) => { if (e.name !== 'AbortError' && seq === ibatm.seq) showError(String(e)); });
}

// --- the weight neighbourhood: each weight − and + a step, as thumbnails ---------------
function requestNeighbourhood(seq) {
  const box = $('neighbourhood');
  if (state['compositing.mode'] !== 'ibatm') { box.textContent = 'weights act in ibatm mode'; return; }
  const ctl = thumbRequest = new AbortController();
  fetch('/api/neighbourhood', {method: 'POST', headers, signal: ctl.signal, body: JSON.stringify({set: state, size: 72})})
    .then(async (res) => {
      if (res.status === 204 || !res.ok) return;
      const labels = JSON.parse(res.headers.get('X-Ibatm-Thumbs'));
      const bytes = new Uint8Array(await res.arrayBuffer());
      if (seq !== ibatm.seq) return;
      box.textContent = '';
      let offset = 0;
      for (let i = 0; i < labels.length; i += 2) {
        const cell = document.createElement('div');
        const name = document.createElement('div');
        name.textContent = labels[i].measure;
        cell.appendChild(name);
        for (const t of [labels[i], labels[i + 1]]) {
          const c = document.createElement('canvas');
          c.width = t.width; c.height = t.height;
          c.title = `${t.measure} ${t.sign < 0 ? 'down' : 'up'} to ${round(t.weight)} (click to go there)`;
          const ctx = c.getContext('2d'), img = ctx.createImageData(t.width, t.height);
          for (let p = 0; p < t.width * t.height; ++p, offset += 3) {
            img.data.set([bytes[offset], bytes[offset + 1], bytes[offset + 2], 255], 4 * p);
          }
          ctx.putImageData(img, 0, 0);
          c.addEventListener('click', () => { state['compositing.weights.' + t.measure] = round(t.weight); changed(); });
          cell.appendChild(c);
        }
        box.appendChild(cell);
      }
      ibatm.thumbnails = labels.length;
    })
    .catch(() => {});
}

// --- camera: drag to orbit, wheel to zoom, six axis views -------------------------------
function cameraControls() {
  const canvas = $('frame');
  let last = null;
  canvas.addEventListener('pointerdown', (e) => { last = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); });
  canvas.addEventListener('pointerup', () => { last = null; });
  canvas.addEventListener('pointermove', (e) => {
    if (!last) return;
    const dx = e.clientX - last[0], dy = e.clientY - last[1];
    last = [e.clientX, e.clientY];
    let az = state['camera.azimuth'] - 0.4 * dx;
    az = ((az + 180) % 360 + 360) % 360 - 180;
    state['camera.azimuth'] = round(az);
    state['camera.elevation'] = round(Math.max(-90, Math.min(90, state['camera.elevation'] + 0.4 * dy)));
    changed();
  });
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    state['camera.zoom'] = round(Math.max(0.1, Math.min(20, state['camera.zoom'] * Math.exp(-0.0015 * e.deltaY))));
    changed();
  }, {passive: false});
  // The orbit camera's eye is at (cos el cos az, cos el sin az, sin el) from the centre.
  const views = {'+x': [0, 0], '-x': [180, 0], '+y': [90, 0], '-y': [-90, 0], '+z': [0, 90], '-z': [0, -90]};
  for (const b of document.querySelectorAll('#axes button')) {
    b.addEventListener('click', () => {
      [state['camera.azimuth'], state['camera.elevation']] = views[b.dataset.view];
      changed();
    });
  }
}

// --- files ----------------------------------------------------------------------------
function post(path, body) {
  return fetch(path, {method: 'POST', headers, body: JSON.stringify(body)})
    .then(async (res) => {
      const r = await res.json();
      if (!res.ok) throw new Error(r.error);
      return r;
    });
}
function fileButtons() {
  const say = (text) => { $('message').textContent = text; };
  const fail = (e) => { say(''); showError(e.message); };
  $('save').addEventListener('click', () => post('/api/save', {name: $('name').value, set: state})
    .then((r) => say('saved ' + r.file)).catch(fail));
  $('add').addEventListener('click', () => post('/api/experiment', {experiment: $('experiment').value, variant: $('name').value, set: state})
    .then((r) => say('added to ' + r.file)).catch(fail));
  $('export').addEventListener('click', () => post('/api/export', {name: $('name').value, set: state})
    .then((r) => say('exported ' + r.exr + ', ' + r.png)).catch(fail));
}

fetch('/api/info', {headers}).then((r) => r.json()).then((i) => {
  info = i;
  state = initialState();
  ibatm.state = () => Object.assign({}, state);
  buildControls();
  cameraControls();
  fileButtons();
  changed();
});
