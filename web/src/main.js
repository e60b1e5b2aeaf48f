// gust_viz page: connects to the WebSocket of the server that served it and draws the
// scene updates (one JSON object per message, field "type" = channel; docs/viewer.md).
// World frame: x forward, y left, z up (metres). window.gustScene exposes what is drawn,
// for tests and for poking at in the console.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { SceneView } from './scene_view.js';

const container = document.getElementById('view');
let renderer = null;
try {
  renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio);
  renderer.setSize(window.innerWidth, window.innerHeight);
  container.appendChild(renderer.domElement);
} catch (e) {
  // No WebGL (e.g. a headless browser without a software rasteriser): the scene is still
  // built and counted, just not drawn.
  renderer = null;
  const note = document.createElement('div');
  note.id = 'nowebgl';
  note.textContent = 'WebGL is not available: ' + e.message;
  document.body.appendChild(note);
}

const camera = new THREE.PerspectiveCamera(55, window.innerWidth / window.innerHeight, 0.05, 500);
camera.up.set(0, 0, 1);
// Behind and above, looking along +x (the way to the goal in the scenarios): between the
// walls of a corridor the vehicle stays in sight.
const FOLLOW_OFFSET = new THREE.Vector3(-5.5, -1.2, 5.0);
const controls = new OrbitControls(camera, renderer ? renderer.domElement : document.body);
controls.target.set(2, 0, 1);
camera.position.copy(controls.target).add(FOLLOW_OFFSET);
controls.update();

const view = new SceneView();
window.gustScene = view.counts;

// Render on demand (new data, camera moved), at most ~30 frames per second: a software
// rasteriser (headless, no GPU) then keeps up, and an idle page costs nothing.
let dirty = true;
controls.addEventListener('change', () => (dirty = true));

window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  if (renderer) renderer.setSize(window.innerWidth, window.innerHeight);
  dirty = true;
});

const follow = document.getElementById('follow');
let lastFrame = performance.now();
function animate(now) {
  requestAnimationFrame(animate);
  const dt = Math.min(1, (now - lastFrame) / 1000);
  if (dt < 0.03 && !dirty) return;
  if (follow.checked && view.hasVehicle()) {
    // Ease the orbit target toward the vehicle (time constant 0.3 s), camera along.
    const d = view.vehiclePosition().sub(controls.target);
    if (d.lengthSq() > 1e-6) {
      d.multiplyScalar(1 - Math.exp(-dt / 0.3));
      controls.target.add(d);
      camera.position.add(d);
      dirty = true;
    }
  }
  lastFrame = now;
  if (!dirty) return;
  dirty = false;
  controls.update();
  if (renderer) {
    const t = performance.now();
    renderer.render(view.scene, camera);
    view.counts.renderMs = performance.now() - t;
  }
  view.counts.frames++;
}
requestAnimationFrame(animate);

// WebSocket with reconnect: the server sends the latest of every channel on connect.
const linkEl = document.getElementById('link');
function connect() {
  const proto = location.protocol === 'https:' ? 'wss' : 'ws';
  const ws = new WebSocket(`${proto}://${location.host}/ws`);
  ws.onopen = () => {
    linkEl.textContent = 'live';
    view.counts.connected = true;
  };
  ws.onmessage = (ev) => {
    try {
      view.apply(JSON.parse(ev.data));
      dirty = true;
    } catch (e) {
      view.counts.errors++;
      console.error('gust_viz: bad update', e);
    }
  };
  ws.onclose = () => {
    linkEl.textContent = 'disconnected (retrying)';
    view.counts.connected = false;
    setTimeout(connect, 1000);
  };
}
connect();
