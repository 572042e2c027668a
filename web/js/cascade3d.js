// The cascade in 3D: the sample's outline (the cylinder and its two clamped layers) and every
// break event as a point at its position, coloured by strain, burst or pre/post peak and sized
// by energy; a slider and a play button grow the cloud along the loading, and a callback moves
// the σ(ε) cursor with it. three.js (served at /vendor/three, web/README.md) is loaded only when
// the browser has WebGL 2; without it the section says so and the rest of the page is untouched.
// One THREE.Points draw call with a small shader: the slider only changes a uniform, so 10⁵
// events stay interactive.
import { api } from './api.js';
import { EventCloud, colourEvents, eventsPageSize, sizeEvents, sizeRangeFor, streamEvents } from './cascade_data.js';
import { COLORS } from './colors.js';
import { el, errorBox, int, num } from './format.js';
import { runFields } from './model.js';

const BACKGROUND = 0x1d2128;
const OUTLINE = 0x8a9099;
const PLAY_SECONDS = 8;

export function webgl2Available() {
  try {
    return Boolean(document.createElement('canvas').getContext('webgl2'));
  } catch {
    return false;
  }
}

const VERTEX = `
  attribute vec3 colour;
  attribute float diameter;
  attribute float progress;
  uniform float limit;
  uniform float pixels;
  uniform float reference;
  varying vec3 vColour;
  void main() {
    vColour = colour;
    vec4 mv = modelViewMatrix * vec4(position, 1.0);
    gl_Position = projectionMatrix * mv;
    // Events after the slider are moved outside the clip volume: nothing to rasterise.
    if (!(progress <= limit)) gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
    gl_PointSize = max(1.0, diameter * pixels * reference / max(-mv.z, 1e-3));
  }`;
const FRAGMENT = `
  varying vec3 vColour;
  void main() {
    vec2 d = gl_PointCoord - vec2(0.5);
    if (dot(d, d) > 0.25) discard;
    gl_FragColor = vec4(vColour, 1.0);
  }`;

// Orbit about a target: drag turns, wheel zooms, shift-drag (or right-drag) pans; z is up.
class Orbit {
  constructor(THREE, camera, dom, onChange) {
    this.THREE = THREE;
    this.camera = camera;
    this.dom = dom;
    this.onChange = onChange;
    this.target = new THREE.Vector3();
    this.azimuth = 0;
    this.elevation = 0;
    this.distance = 1;
    this.home = null;
    const down = (ev) => {
      ev.preventDefault();
      dom.setPointerCapture(ev.pointerId);
      this.drag = { x: ev.clientX, y: ev.clientY, pan: ev.shiftKey || ev.button === 2 };
    };
    const move = (ev) => {
      if (!this.drag) return;
      const dx = ev.clientX - this.drag.x;
      const dy = ev.clientY - this.drag.y;
      this.drag.x = ev.clientX;
      this.drag.y = ev.clientY;
      if (this.drag.pan) this.pan(dx, dy);
      else {
        this.azimuth -= dx * 0.008;
        this.elevation = Math.max(-1.5, Math.min(1.5, this.elevation + dy * 0.008));
      }
      this.apply();
    };
    const up = () => { this.drag = null; };
    const wheel = (ev) => {
      ev.preventDefault();
      this.distance *= Math.exp(Math.max(-1, Math.min(1, ev.deltaY * 0.0015)));
      this.apply();
    };
    dom.addEventListener('pointerdown', down);
    dom.addEventListener('pointermove', move);
    dom.addEventListener('pointerup', up);
    dom.addEventListener('pointercancel', up);
    dom.addEventListener('wheel', wheel, { passive: false });
    dom.addEventListener('contextmenu', (ev) => ev.preventDefault());
    dom.addEventListener('dblclick', () => this.reset());
  }

  pan(dx, dy) {
    const THREE = this.THREE;
    const scale = (2 * this.distance * Math.tan((this.camera.fov * Math.PI) / 360)) / Math.max(1, this.dom.clientHeight);
    const right = new THREE.Vector3().setFromMatrixColumn(this.camera.matrix, 0);
    const up = new THREE.Vector3().setFromMatrixColumn(this.camera.matrix, 1);
    this.target.addScaledVector(right, -dx * scale).addScaledVector(up, dy * scale);
  }

  setHome(target, distance) {
    this.home = { target: target.clone(), distance, azimuth: -0.9, elevation: 0.25 };
    this.reset();
  }

  reset() {
    if (!this.home) return;
    this.target.copy(this.home.target);
    this.distance = this.home.distance;
    this.azimuth = this.home.azimuth;
    this.elevation = this.home.elevation;
    this.apply();
  }

  apply() {
    const c = Math.cos(this.elevation);
    this.camera.position.set(
      this.target.x + this.distance * c * Math.cos(this.azimuth),
      this.target.y + this.distance * c * Math.sin(this.azimuth),
      this.target.z + this.distance * Math.sin(this.elevation));
    this.camera.up.set(0, 0, 1);
    this.camera.lookAt(this.target);
    this.camera.updateMatrixWorld();
    this.onChange();
  }
}

// The outline: rings at the base, the clamp faces and the top, eight generatrices, and the two
// clamped layers as translucent slabs. An imported catalogue has no sample: its events' box.
function outline(THREE, shape) {
  const group = new THREE.Group();
  const line = new THREE.LineBasicMaterial({ color: OUTLINE });
  if (shape.kind === 'cylinder') {
    const { radius, height, clamp } = shape;
    const ring = (z) => {
      const pts = [];
      for (let k = 0; k <= 96; k++) {
        const a = (k / 96) * 2 * Math.PI;
        pts.push(new THREE.Vector3(radius * Math.cos(a), radius * Math.sin(a), z));
      }
      return new THREE.Line(new THREE.BufferGeometry().setFromPoints(pts), line);
    };
    const levels = [0, height];
    if (clamp > 0 && 2 * clamp < height) levels.push(clamp, height - clamp);
    for (const z of levels) group.add(ring(z));
    const sides = [];
    for (let k = 0; k < 8; k++) {
      const a = (k / 8) * 2 * Math.PI;
      sides.push(new THREE.Vector3(radius * Math.cos(a), radius * Math.sin(a), 0),
        new THREE.Vector3(radius * Math.cos(a), radius * Math.sin(a), height));
    }
    group.add(new THREE.LineSegments(new THREE.BufferGeometry().setFromPoints(sides), line));
    if (clamp > 0 && 2 * clamp < height) {
      const slab = new THREE.MeshBasicMaterial({ color: OUTLINE, transparent: true, opacity: 0.16, depthWrite: false, side: THREE.DoubleSide });
      for (const z0 of [0, height - clamp]) {
        const g = new THREE.CylinderGeometry(radius, radius, clamp, 64, 1, false);
        g.rotateX(Math.PI / 2);
        g.translate(0, 0, z0 + clamp / 2);
        group.add(new THREE.Mesh(g, slab));
      }
    }
  } else {
    const { lo, hi } = shape;
    const box = new THREE.Box3(new THREE.Vector3(...lo), new THREE.Vector3(...hi));
    group.add(new THREE.Box3Helper(box, OUTLINE));
  }
  return group;
}

function shapeOf(run, cloud) {
  const d = Number(run?.sample?.diameter);
  const h = Number(run?.sample?.final_height) || Number(run?.sample?.height);
  if (d > 0 && h > 0) return { kind: 'cylinder', radius: d / 2, height: h, clamp: Number(run?.clamp_thickness) || 0 };
  return { kind: 'box', ...cloud.bounds() };
}

function legendFor(mode, { lo, hi, variable, peak }) {
  if (mode === 'phase') {
    return el('span', { class: 'cascade-legend' }, el('span', { class: 'swatch', style: `background:${COLORS.pre}` }), ' pre-peak ',
      el('span', { class: 'swatch', style: `background:${COLORS.post}` }), ` post-peak (ε_c = ${num(peak, 4)})`);
  }
  if (mode === 'burst') return el('span', { class: 'cascade-legend' }, 'one colour per burst (at the page’s t_c); grey: no burst');
  return el('span', { class: 'cascade-legend' }, `${variable} ${num(lo, 3)} `, el('span', { class: 'colour-bar' }), ` ${num(hi, 3)}`);
}

// Mounts the view into `container`. options: run (the summary), onProgress(value) when the
// slider moves (value in the loading variable), bursts (set later through setBursts).
export function mountCascade(container, { runId, run, pageSize, onProgress = () => {} }) {
  const imported = runFields.kind(run) === 'imported';
  const variable = imported ? 't' : 'strain';
  const variableLabel = imported ? `t [${runFields.timeUnit(run)}]` : 'ε';
  const peak = runFields.peakStrain(run);
  const state = { stopped: false, limit: Infinity, mode: 'strain', bursts: null, playing: null };

  const status = el('span', { class: 'muted cascade-status' }, 'Loading events…');
  const slider = el('input', { type: 'range', id: 'cascade-slider', min: '0', max: '1', step: 'any', value: '1', disabled: '',
    'aria-label': `show the events up to this ${imported ? 'time' : 'strain'}` });
  const sliderValue = el('output', { id: 'cascade-limit', for: 'cascade-slider', class: 'num' }, '—');
  const play = el('button', { type: 'button', id: 'cascade-play', disabled: '' }, '▶ Play');
  const reset = el('button', { type: 'button', id: 'cascade-reset', disabled: '' }, 'Reset view');
  const modeSelect = el('select', { id: 'cascade-colour', 'aria-label': 'colour the events by' },
    el('option', { value: 'strain' }, imported ? 'time' : 'strain'),
    el('option', { value: 'burst' }, 'burst'),
    ...(imported || !Number.isFinite(peak) ? [] : [el('option', { value: 'phase' }, 'pre / post peak')]));
  const legend = el('span', { class: 'cascade-legend-slot' });
  const stage = el('div', { class: 'cascade-stage', id: 'cascade-stage' });
  const controls = el('div', { class: 'cascade-controls' },
    el('label', {}, 'colour by ', modeSelect), play,
    el('label', { class: 'cascade-slider-label' }, `${variableLabel} ≤ `, slider), sliderValue, reset, status);
  container.replaceChildren(controls, el('div', { class: 'cascade-legend-row' }, legend,
    el('span', { class: 'muted' }, ' · point size grows with the break energy (log) · drag: turn, wheel: zoom, shift-drag: pan, double-click: reset')), stage);
  container.dataset.state = 'loading';
  container.dataset.loaded = '0';
  container.dataset.drawn = '0';

  if (!webgl2Available()) {
    container.dataset.state = 'nowebgl';
    controls.remove();
    legend.parentElement.remove();
    stage.replaceChildren(el('div', { class: 'plot-empty cascade-nowebgl', id: 'cascade-nowebgl' },
      'WebGL 2 is not available in this browser (disabled, or no graphics driver), so the 3D view of the break events is off. ',
      'Everything else on this page works; the events are in the downloads below and at ',
      el('a', { href: `runs/${encodeURIComponent(runId)}/events` }, `/runs/${runId}/events`), '.'));
    return { setBursts() {}, reload() {}, dispose() { state.stopped = true; } };
  }

  let gfx = null;  // three.js objects, once the module is loaded
  const cloud = new EventCloud();
  let total;  // the run's event count, from the first page: point sizes do not change as pages arrive
  const expected = () => Math.max(cloud.n, total ?? 0);

  function updateCount() {
    const drawn = cloud.countUpTo(state.limit);
    container.dataset.drawn = String(drawn);
    container.dataset.limit = String(state.limit);
    const shown = Number.isFinite(state.limit) ? state.limit : cloud.range().hi;
    sliderValue.textContent = `${num(shown, 4)} · ${int(drawn)} of ${int(cloud.n)} events`;
    return drawn;
  }

  function render() {
    if (!gfx || state.stopped) return;
    gfx.renderer.render(gfx.scene, gfx.camera);
  }
  let pending = false;
  function requestRender() {
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => { pending = false; render(); });
  }

  function setLimit(value, { fromSlider = false } = {}) {
    state.limit = value;
    // The whole cloud as a finite float: GLSL has no portable infinity literal.
    if (gfx) gfx.material.uniforms.limit.value = Number.isFinite(value) ? value : 3e38;
    if (!fromSlider) slider.value = Number.isFinite(value) ? String(value) : slider.max;
    updateCount();
    onProgress(value);
    requestRender();
  }

  function rebuildAttributes() {
    if (!gfx) return;
    const { THREE } = gfx;
    const g = gfx.geometry;
    g.dispose();  // frees the GPU buffers of the attributes replaced below; the geometry stays usable
    g.setAttribute('position', new THREE.BufferAttribute(cloud.position.subarray(0, 3 * cloud.n), 3));
    g.setAttribute('progress', new THREE.BufferAttribute(new Float32Array(cloud.progress.subarray(0, cloud.n)), 1));
    g.setAttribute('colour', new THREE.BufferAttribute(colourEvents(cloud, state.mode, { peak, bursts: state.bursts, pre: COLORS.pre, post: COLORS.post }), 3));
    g.setAttribute('diameter', new THREE.BufferAttribute(sizeEvents(cloud, sizeRangeFor(expected())), 1));
    g.setDrawRange(0, cloud.n);
    g.computeBoundingSphere();
    const { lo, hi } = cloud.range();
    if (Number.isFinite(lo)) {
      slider.min = String(Math.min(0, lo));
      slider.max = String(hi);
    }
    legend.replaceChildren(legendFor(state.mode, { lo, hi, variable: variableLabel, peak }));
    requestRender();
  }

  function resize() {
    if (!gfx) return;
    const w = Math.max(320, stage.clientWidth);
    const h = Math.round(Math.min(620, Math.max(360, w * 0.55)));
    gfx.renderer.setSize(w, h);
    gfx.camera.aspect = w / h;
    gfx.camera.updateProjectionMatrix();
    gfx.material.uniforms.pixels.value = gfx.renderer.getPixelRatio();
    render();
  }

  function frame(shape) {
    const { THREE } = gfx;
    if (gfx.outline) gfx.scene.remove(gfx.outline);
    gfx.outline = outline(THREE, shape);
    gfx.scene.add(gfx.outline);
    const centre = shape.kind === 'cylinder'
      ? new THREE.Vector3(0, 0, shape.height / 2)
      : new THREE.Vector3(...shape.lo.map((l, d) => (l + shape.hi[d]) / 2));
    const extent = shape.kind === 'cylinder' ? Math.hypot(shape.radius, shape.height / 2)
      : Math.max(1e-9, Math.hypot(...shape.hi.map((h, d) => (h - shape.lo[d]) / 2)));
    const distance = extent / Math.sin((gfx.camera.fov * Math.PI) / 360) * 1.05;
    gfx.camera.near = distance / 100;
    gfx.camera.far = distance * 100;
    gfx.camera.updateProjectionMatrix();
    gfx.material.uniforms.reference.value = distance;
    gfx.orbit.setHome(centre, distance);
  }

  // The outline is known from the sample's figures, or (no sample) once events give a box.
  function frameIfKnown() {
    const shape = shapeOf(run, cloud);
    if (shape.kind !== 'cylinder' && cloud.n === 0) return false;
    frame(shape);
    return true;
  }

  // The events stream in while three.js loads; whichever comes second draws. Times in the
  // dataset are milliseconds since the page's navigation (performance.now()).
  async function start() {
    const events = load();
    const ready = await createRenderer();
    const loaded = await events;
    if (ready && loaded && !state.stopped) finish();
  }

  async function createRenderer() {
    const THREE = await import('../vendor/three/three.module.js');
    if (state.stopped) return false;
    let renderer;
    try {
      // No multisampling: round points come from the fragment shader, and with software
      // WebGL four samples per pixel cost more than the smoother outline is worth.
      renderer = new THREE.WebGLRenderer({ antialias: false, alpha: false });
    } catch (e) {
      container.dataset.state = 'nowebgl';
      stage.replaceChildren(el('div', { class: 'plot-empty cascade-nowebgl', id: 'cascade-nowebgl' },
        `WebGL could not start (${e.message}), so the 3D view is off; everything else on this page works.`));
      return false;
    }
    renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
    renderer.setClearColor(BACKGROUND, 1);
    stage.replaceChildren(renderer.domElement);
    renderer.domElement.id = 'cascade-canvas';
    const scene = new THREE.Scene();
    const camera = new THREE.PerspectiveCamera(35, 1.6, 0.1, 1000);
    const geometry = new THREE.BufferGeometry();
    const material = new THREE.ShaderMaterial({
      vertexShader: VERTEX, fragmentShader: FRAGMENT,
      uniforms: { limit: { value: 3e38 }, pixels: { value: 1 }, reference: { value: 1 } },
    });
    const points = new THREE.Points(geometry, material);
    points.frustumCulled = false;
    scene.add(points);
    gfx = { THREE, renderer, scene, camera, geometry, material, points, outline: null, framed: false };
    gfx.orbit = new Orbit(THREE, camera, renderer.domElement, requestRender);
    gfx.resizeObserver = new ResizeObserver(resize);
    gfx.resizeObserver.observe(stage);
    resize();
    container.__cascade = api3d();
    show();
    return true;
  }

  // Draws what has arrived so far (once three.js is there).
  function show() {
    if (!gfx || state.stopped) return;
    gfx.framed = gfx.framed || frameIfKnown();
    rebuildAttributes();
    if (!Number.isFinite(state.limit)) setLimit(Infinity);
    else updateCount();
    if (cloud.n > 0 && container.dataset.firstPictureMs === undefined) {
      render();
      container.dataset.firstPictureMs = String(Math.round(performance.now()));
    }
  }

  // Reads every event into the cloud; false when it failed or the view was closed.
  async function load() {
    cloud.n = 0;
    status.textContent = 'Loading events…';
    container.dataset.state = 'loading';
    try {
      await streamEvents(
        (after, limit) => api.eventsPage(runId, { after, limit }),
        (events, { loaded, total: all }) => {
          total = all;
          if (total !== undefined) cloud.reserve(total);
          cloud.append(events, variable);
          container.dataset.loaded = String(cloud.n);
          status.textContent = total !== undefined && loaded < total ? `loading events ${int(loaded)} / ${int(total)}…` : '';
          show();
        },
        { shouldStop: () => state.stopped, pageSize: eventsPageSize(pageSize) });
    } catch (e) {
      container.dataset.state = 'error';
      status.replaceChildren(errorBox(e, 'Events'));
      return false;
    }
    return !state.stopped;
  }

  function finish() {
    show();
    if (gfx && !gfx.framed) gfx.framed = frameIfKnown();
    container.dataset.allLoadedMs = String(Math.round(performance.now()));
    status.textContent = cloud.n ? '' : 'This run has no break events yet.';
    for (const c of [slider, play]) c.disabled = cloud.n === 0;
    reset.disabled = false;
    setLimit(Infinity);
    slider.value = slider.max;
    render();
    container.dataset.state = cloud.n ? 'drawn' : 'empty';
  }

  function stopPlaying() {
    if (state.playing) cancelAnimationFrame(state.playing.raf);
    state.playing = null;
    play.textContent = '▶ Play';
  }

  function startPlaying() {
    const lo = Number(slider.min);
    const hi = Number(slider.max);
    let from = Number.isFinite(state.limit) && state.limit < hi ? state.limit : lo;
    const t0 = performance.now();
    play.textContent = '❚❚ Pause';
    const step = (now) => {
      const v = from + ((hi - lo) * (now - t0)) / (PLAY_SECONDS * 1000);
      setLimit(Math.min(hi, v));
      if (v >= hi) { stopPlaying(); return; }
      state.playing = { raf: requestAnimationFrame(step) };
    };
    state.playing = { raf: requestAnimationFrame(step) };
  }

  slider.addEventListener('input', () => {
    stopPlaying();
    const v = Number(slider.value);
    setLimit(v >= Number(slider.max) ? Infinity : v, { fromSlider: true });
  });
  play.addEventListener('click', () => (state.playing ? stopPlaying() : startPlaying()));
  reset.addEventListener('click', () => gfx?.orbit.reset());
  modeSelect.addEventListener('change', () => {
    state.mode = modeSelect.value;
    rebuildAttributes();
  });

  // What the browser test and the benchmark drive: the real render path, read back as pixels.
  // The drawing buffer as RGBA bytes, just rendered.
  function readBuffer() {
    render();
    const gl = gfx.renderer.getContext();
    const px = new Uint8Array(gl.drawingBufferWidth * gl.drawingBufferHeight * 4);
    gl.readPixels(0, 0, gl.drawingBufferWidth, gl.drawingBufferHeight, gl.RGBA, gl.UNSIGNED_BYTE, px);
    return px;
  }

  function api3d() {
    return {
      renderNow: render,
      // Pixels of the drawing buffer that belong to points: saturated colours, where the
      // background and the outline are grey.
      pointPixels() {
        const px = readBuffer();
        let n = 0;
        for (let i = 0; i < px.length; i += 4) {
          const hi = Math.max(px[i], px[i + 1], px[i + 2]);
          const lo = Math.min(px[i], px[i + 1], px[i + 2]);
          if (hi - lo > 40) n++;
        }
        return n;
      },
      // A digest (FNV-1a) of the whole drawing buffer: equal digests, the same picture.
      digest() {
        const px = readBuffer();
        let hash = 0x811c9dc5;
        for (let i = 0; i < px.length; i++) hash = Math.imul(hash ^ px[i], 0x01000193);
        return (hash >>> 0).toString(16);
      },
      // Where the camera is and what it looks at, in the sample's coordinates.
      view() {
        const { camera, orbit } = gfx;
        return { position: camera.position.toArray(), target: orbit.target.toArray(), distance: orbit.distance };
      },
      // Turns the camera every animation frame for `ms` and counts the frames drawn (each one
      // waited for with gl.finish, so the figure is what the renderer sustains).
      benchmark(ms = 5000) {
        return new Promise((resolve) => {
          const gl = gfx.renderer.getContext();
          let frames = 0;
          const t0 = performance.now();
          const tick = (now) => {
            gfx.orbit.azimuth += 0.02;
            gfx.orbit.apply();
            render();
            gl.finish();
            frames++;
            if (now - t0 < ms) requestAnimationFrame(tick);
            else resolve({ frames, seconds: (performance.now() - t0) / 1000, fps: frames / ((performance.now() - t0) / 1000), events: cloud.n });
          };
          requestAnimationFrame(tick);
        });
      },
    };
  }

  start().catch((e) => {
    container.dataset.state = 'error';
    status.replaceChildren(errorBox(e, '3D view'));
  });

  return {
    setBursts(bursts) {
      state.bursts = bursts;
      if (state.mode === 'burst') rebuildAttributes();
    },
    reload() {
      if (gfx) load().then((ok) => { if (ok && !state.stopped) finish(); });
    },
    dispose() {
      state.stopped = true;
      stopPlaying();
      if (gfx) {
        gfx.resizeObserver.disconnect();
        gfx.geometry.dispose();
        gfx.material.dispose();
        gfx.renderer.dispose();
        gfx.renderer.forceContextLoss?.();
      }
      container.__cascade = null;
    },
  };
}

