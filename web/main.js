// The illume page: controls → WebRenderer (wasm) → canvas. The image goes from wasm memory
// to the canvas as one ImageData over the RGBA8 framebuffer; no JavaScript touches pixels.
import init, { WebRenderer } from './pkg/illume.js';

const $ = (id) => document.getElementById(id);
const canvas = $('canvas');
const ctx = canvas.getContext('2d');

const wasm = await init();
const r = new WebRenderer();

// ---------------------------------------------------------------------------------------
// State that is not a form control: the camera orbit and the split position.
const view = { yaw: 0, pitch: 0, zoom: 1, split: 0.5 };
const userModels = new Map(); // menu value → { name, bytes, mtls }
let current = 'teapot';        // menu value of the model shown
let frames = 0;
let lastMs = NaN;
let lastPipelineMs = NaN;
const recent = [];             // last frame times, for the median shown
let message = null;            // { kind: 'error' | 'warning', source: 'load' | 'render' }

// ---------------------------------------------------------------------------------------
// Messages
function showMessage(text, kind = 'error', source = 'load') {
  $('message-text').textContent = text;
  $('message').className = kind === 'warning' ? 'warning' : '';
  $('message').hidden = false;
  message = { kind, source };
}
function clearMessage(source) {
  if (message && (source === undefined || message.source === source)) {
    $('message').hidden = true;
    message = null;
  }
}
$('message-close').addEventListener('click', () => clearMessage());

// ---------------------------------------------------------------------------------------
// Form controls → renderer
const num = (id) => parseFloat($(id).value);
const srgbToLinear = (c) => (c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4);
function colour(id) {
  const hex = $(id).value; // #rrggbb
  return [1, 3, 5].map((i) => srgbToLinear(parseInt(hex.slice(i, i + 2), 16) / 255));
}

function showModes() {
  const refl = $('reflection').value;
  const light = $('light-type').value;
  const modes = {
    'only-phong': refl === 'phong' || refl === 'blinn-phong',
    'only-ct': refl === 'cook-torrance',
    'only-dielectric': $('metal').value === '',
    'only-directional': light === 'directional',
    'only-positional': light !== 'directional',
    'only-spot': light === 'spot',
    'only-area': light === 'area',
  };
  for (const [cls, on] of Object.entries(modes)) {
    for (const el of document.getElementsByClassName(cls)) {
      // an element is shown only when every mode class it carries is on
      const show = [...el.classList].every((c) => !(c in modes) || modes[c]);
      el.toggleAttribute('hidden-by-mode', !show);
    }
  }
  if (refl === 'lambert') $('ks').closest('label').setAttribute('hidden-by-mode', '');
  $('flap-ranges').classList.toggle('disabled', !$('flaps').checked);
  $('compare').disabled = !$('split').checked;
  $('custom-material').classList.toggle('disabled', $('file-materials').checked);
  for (const input of document.querySelectorAll('label.range input')) {
    input.nextElementSibling.textContent = input.value;
  }
}

function apply() {
  r.set_shading($('shading').value);
  r.set_compare($('split').checked ? $('compare').value : '');
  r.set_split(view.split);
  r.set_file_materials($('file-materials').checked);
  r.set_reflection($('reflection').value);
  const kd = colour('kd-colour').map((c) => c * num('kd'));
  r.set_coefficients(num('ka'), kd[0], kd[1], kd[2], num('ks'), num('n'));
  r.set_cook_torrance(num('roughness'), $('distribution').value === 'ggx', $('metal').value, num('ior'));
  r.set_two_sided($('two-sided').checked);
  r.set_light_type($('light-type').value);
  r.set_light_direction(num('dir-x'), num('dir-y'), num('dir-z'));
  r.set_light_position(num('pos-x'), num('pos-y'), num('pos-z'));
  const lc = colour('light-colour');
  r.set_light_intensity(num('intensity'), lc[0], lc[1], lc[2]);
  r.set_ambient(num('ambient'));
  r.set_spot(num('exponent'), num('cone'), num('soft'));
  r.set_flaps($('flaps').checked, num('fx0'), num('fx1'), num('fy0'), num('fy1'), num('fz0'), num('fz1'));
  r.set_area(num('area-size'), num('area-samples'));
  const [w, h] = $('resolution').value.split('x').map(Number);
  if (w !== r.width() || h !== r.height()) r.set_size(w, h);
  r.set_orbit(view.yaw, view.pitch, view.zoom);
}

// ---------------------------------------------------------------------------------------
// Rendering, coalesced to one frame per animation frame
let pending = false;
function schedule() {
  if (!pending) {
    pending = true;
    requestAnimationFrame(draw);
  }
}

function draw() {
  pending = false;
  showModes();
  try {
    apply();
    lastMs = r.render();
    lastPipelineMs = r.frame_ms();
  } catch (e) {
    showMessage(`Cannot render: ${e.message ?? e}`, 'error', 'render');
    frames++;
    return;
  }
  clearMessage('render');
  const w = r.width();
  const h = r.height();
  if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
  }
  // A view of the framebuffer inside wasm memory (taken after render: memory may have grown).
  const pixels = new Uint8ClampedArray(wasm.memory.buffer, r.pixels_ptr(), r.pixels_len());
  ctx.putImageData(new ImageData(pixels, w, h), 0, 0);
  frames++;
  recent.push(lastMs);
  if (recent.length > 15) recent.shift();
  const median = [...recent].sort((a, b) => a - b)[recent.length >> 1];
  $('frame-time').textContent = `${lastMs.toFixed(1)} ms`;
  $('pipeline-time').textContent = `pipeline ${lastPipelineMs.toFixed(1)} · set-up ${r.setup_ms().toFixed(1)} · `
    + `encode ${r.encode_ms().toFixed(1)} ms · median frame ${median.toFixed(1)} ms`;
  $('tri-count').textContent = `${r.triangle_count().toLocaleString('en')} triangles`;
  $('frag-count').textContent = `${r.fragments_shaded().toLocaleString('en')} fragments`;
  placeSplit();
}

function placeSplit() {
  const on = $('split').checked;
  $('split-line').hidden = !on;
  if (!on) return;
  const col = r.split_column();
  $('split-line').style.left = `${(100 * col) / r.width()}%`;
  const name = (v) => $('shading').querySelector(`option[value="${v}"]`).textContent.split(' ')[0];
  $('split-left').textContent = name($('shading').value);
  $('split-right').textContent = name($('compare').value);
}

// ---------------------------------------------------------------------------------------
// Models
function syncAfterLoad() {
  $('file-materials').disabled = !r.has_file_materials();
  $('file-materials').checked = r.uses_file_materials();
  const warn = r.warning();
  if (warn) showMessage(warn, 'warning'); else clearMessage('load');
}

// The rest view is the common scene's camera (on +Z, level), except where that sees too little.
const REST_VIEW = { 'cube-on-plane': [-30, 25, 1.1] };
function resetView() {
  [view.yaw, view.pitch, view.zoom] = REST_VIEW[current] ?? [0, 0, 1];
}

function addModelOption(value, label) {
  let opt = $('model').querySelector(`option[value="${CSS.escape(value)}"]`);
  if (!opt) {
    opt = document.createElement('option');
    opt.value = value;
    opt.textContent = label;
    $('model').append(opt);
  }
  return opt;
}

async function selectModel(value) {
  try {
    if (value === 'stanford-bunny') {
      $('frame-time').textContent = 'loading…';
      const res = await fetch('models/stanford-bunny.obj');
      if (!res.ok) throw new Error(`models/stanford-bunny.obj: HTTP ${res.status}`);
      r.clear_mtl();
      r.load_obj('stanford-bunny.obj', new Uint8Array(await res.arrayBuffer()));
    } else if (userModels.has(value)) {
      const m = userModels.get(value);
      r.clear_mtl();
      for (const [n, b] of m.mtls) r.add_mtl(n, b);
      if (isGltf(m.name)) r.load_gltf(m.name, m.bytes);
      else r.load_obj(m.name, m.bytes);
    } else {
      r.load_builtin(value);
    }
  } catch (e) {
    showMessage(`Cannot load ${value}: ${e.message ?? e}`);
    $('model').value = current; // the previous model stays
    return;
  }
  current = value;
  $('model').value = value;
  syncAfterLoad();
  resetView();
  schedule();
}

function isGltf(name) {
  return /\.(gltf|glb)$/i.test(name);
}

async function loadFiles(fileList) {
  const files = [...fileList];
  // A glTF first (its buffers and images beside it), else an OBJ (its MTL and images).
  const models = files.filter((f) => isGltf(f.name));
  if (models.length === 0) models.push(...files.filter((f) => /\.obj$/i.test(f.name)));
  if (models.length === 0) {
    showMessage(`No .obj, .gltf or .glb file among ${files.map((f) => f.name).join(', ') || 'the dropped items'}`);
    return;
  }
  const f = models[0];
  const mtls = [];
  // The other files: material libraries, buffers and the texture images they name.
  for (const g of files.filter((g) => g !== f && /\.(mtl|png|jpe?g|bin)$/i.test(g.name))) {
    mtls.push([g.name, new Uint8Array(await g.arrayBuffer())]);
  }
  const bytes = new Uint8Array(await f.arrayBuffer());
  r.clear_mtl();
  for (const [n, b] of mtls) r.add_mtl(n, b);
  try {
    if (isGltf(f.name)) r.load_gltf(f.name, bytes);
    else r.load_obj(f.name, bytes);
  } catch (e) {
    showMessage(`Cannot load ${f.name}: ${e.message ?? e}`);
    return;
  }
  const value = `user:${f.name}`;
  userModels.set(value, { name: f.name, bytes, mtls });
  addModelOption(value, `${f.name} (yours)`);
  current = value;
  $('model').value = value;
  syncAfterLoad();
  resetView();
  schedule();
}

for (const name of WebRenderer.builtin_models()) addModelOption(name, name);
addModelOption('stanford-bunny', 'stanford-bunny (2.4 MB, fetched)');
$('model').value = 'teapot';
$('model').addEventListener('change', () => selectModel($('model').value));
$('file').addEventListener('change', async (e) => {
  await loadFiles(e.target.files);
  e.target.value = '';
});

// Drag and drop anywhere on the page
let dragDepth = 0;
window.addEventListener('dragenter', (e) => {
  e.preventDefault();
  dragDepth++;
  document.body.classList.add('dragging');
});
window.addEventListener('dragleave', () => {
  if (--dragDepth <= 0) {
    dragDepth = 0;
    document.body.classList.remove('dragging');
  }
});
window.addEventListener('dragover', (e) => e.preventDefault());
window.addEventListener('drop', (e) => {
  e.preventDefault();
  dragDepth = 0;
  document.body.classList.remove('dragging');
  if (e.dataTransfer?.files?.length) loadFiles(e.dataTransfer.files);
});

// ---------------------------------------------------------------------------------------
// Orbit: drag to rotate, wheel to zoom, double-click to reset; drag the split line
let drag = null;
canvas.addEventListener('pointerdown', (e) => {
  drag = { x: e.clientX, y: e.clientY };
  canvas.setPointerCapture(e.pointerId);
  canvas.classList.add('grabbing');
});
canvas.addEventListener('pointermove', (e) => {
  if (!drag) return;
  view.yaw -= (e.clientX - drag.x) * 0.5;
  view.pitch = Math.max(-89, Math.min(89, view.pitch + (e.clientY - drag.y) * 0.5));
  drag = { x: e.clientX, y: e.clientY };
  schedule();
});
const endDrag = () => {
  drag = null;
  canvas.classList.remove('grabbing');
};
canvas.addEventListener('pointerup', endDrag);
canvas.addEventListener('pointercancel', endDrag);
canvas.addEventListener('wheel', (e) => {
  e.preventDefault();
  view.zoom = Math.max(0.2, Math.min(20, view.zoom * Math.exp(-e.deltaY * 0.001)));
  schedule();
}, { passive: false });
canvas.addEventListener('dblclick', () => {
  resetView();
  schedule();
});
$('reset-view').addEventListener('click', () => {
  resetView();
  schedule();
});

let splitDrag = false;
$('split-line').addEventListener('pointerdown', (e) => {
  splitDrag = true;
  $('split-line').setPointerCapture(e.pointerId);
  e.stopPropagation();
});
$('split-line').addEventListener('pointermove', (e) => {
  if (!splitDrag) return;
  const rect = canvas.getBoundingClientRect();
  view.split = Math.max(0, Math.min(1, (e.clientX - rect.left) / rect.width));
  schedule();
});
$('split-line').addEventListener('pointerup', () => { splitDrag = false; });

// Every form control re-renders
for (const el of document.querySelectorAll('#panel input, #panel select')) {
  el.addEventListener('input', schedule);
  el.addEventListener('change', schedule);
}

// For tests and the curious: window.__illume
window.__illume = {
  renderer: r,
  get frames() { return frames; },
  get lastMs() { return lastMs; },
  get lastPipelineMs() { return lastPipelineMs; },
  get message() { return $('message').hidden ? '' : $('message-text').textContent; },
  get model() { return current; },
  ready: false,
};
draw();
window.__illume.ready = true;
