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
camera.position.set(-6, -9, 7);
const controls = new OrbitControls(camera, renderer ? renderer.domElement : document.body);
controls.target.set(4, 0, 1);
controls.update();

const view = new SceneView();
window.gustScene = view.counts;

window.addEventListener('resize', () => {
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
  if (renderer) renderer.setSize(window.innerWidth, window.innerHeight);
});

const follow = document.getElementById('follow');
const lastTarget = new THREE.Vector3();
function animate() {
  requestAnimationFrame(animate);
  if (follow.checked && view.hasVehicle()) {
    // Move the orbit target with the vehicle, keeping the camera offset.
    const p = view.vehiclePosition();
    const d = p.clone().sub(lastTarget);
    if (d.lengthSq() > 0) {
      controls.target.add(d.clone().multiplyScalar(0.15));
      camera.position.add(d.clone().multiplyScalar(0.15));
      lastTarget.add(d.multiplyScalar(0.15));
    }
  }
  controls.update();
  if (renderer) renderer.render(view.scene, camera);
  view.counts.frames++;
}
lastTarget.copy(controls.target);
animate();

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
