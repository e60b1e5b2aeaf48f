// The three.js scene built from gust_viz updates. Every apply(update) replaces the state of
// one channel (map, pose, trail, path, corridor, prediction, force, status, zones, events).
import * as THREE from 'three';

const A_MAX = 4.0; // m/s^2, top of the trail colour ramp
const FORCE_SCALE = 1.0; // m per m/s^2 for the force arrows

// |a_cmd| in [0, A_MAX] -> blue, green, yellow, red.
function rampColour(a, out) {
  if (a === null || a === undefined || !isFinite(a)) return out.setRGB(0.6, 0.6, 0.6);
  const t = Math.min(1, Math.max(0, a / A_MAX));
  return out.setHSL((1 - t) * 0.62, 0.95, 0.5);
}

function disposeObject(obj) {
  obj.traverse((o) => {
    if (o.geometry) o.geometry.dispose();
    if (o.material) (Array.isArray(o.material) ? o.material : [o.material]).forEach((m) => m.dispose());
  });
}

function vec(a) {
  return new THREE.Vector3(a[0], a[1], a[2]);
}

function fmtVec(a) {
  if (!a) return '-';
  const n = Math.hypot(a[0], a[1], a[2]);
  return `${n.toFixed(2)} (${a.map((x) => x.toFixed(2)).join(', ')})`;
}

export class SceneView {
  constructor() {
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0x15181d);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x404040, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.4);
    sun.position.set(-5, -8, 12);
    this.scene.add(sun);
    const grid = new THREE.GridHelper(60, 60, 0x3a4048, 0x262a30);
    grid.rotation.x = Math.PI / 2; // into the x-y plane (z up)
    grid.position.set(10, 0, 0);
    this.scene.add(grid);
    this.scene.add(new THREE.AxesHelper(1));

    this.counts = {
      voxels: 0,
      trailPoints: 0,
      pathPoints: 0,
      polytopes: 0,
      ellipsoids: 0,
      zones: 0,
      events: 0,
      vehicle: false,
      state: '',
      updates: 0,
      byType: {},
      errors: 0,
      frames: 0,
      connected: false,
    };

    this.groups = {};
    for (const name of ['map', 'trail', 'path', 'corridor', 'prediction', 'zones', 'events']) {
      this.groups[name] = new THREE.Group();
      this.groups[name].name = name;
      this.scene.add(this.groups[name]);
    }
    this.vehicle = this.makeVehicle();
    // A vertical stem from the ground finds the vehicle among tall obstacles.
    const stemGeom = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(0, 0, 0), new THREE.Vector3(0, 0, 1)]);
    this.stem = new THREE.Line(stemGeom, new THREE.LineBasicMaterial({ color: 0xffffff, transparent: true, opacity: 0.6 }));
    this.stem.visible = false;
    this.scene.add(this.stem);
    this.vehicle.visible = false;
    this.scene.add(this.vehicle);
    this.estimateMarker = new THREE.Mesh(
      new THREE.SphereGeometry(0.06, 12, 8),
      new THREE.MeshBasicMaterial({ color: 0xffffff, wireframe: true }),
    );
    this.estimateMarker.visible = false;
    this.scene.add(this.estimateMarker);
    this.forceEst = new THREE.ArrowHelper(new THREE.Vector3(0, 1, 0), new THREE.Vector3(), 1, 0xff3df2, 0.2, 0.12);
    this.forceTrue = new THREE.ArrowHelper(new THREE.Vector3(0, 1, 0), new THREE.Vector3(), 1, 0x00e5c0, 0.2, 0.12);
    this.forceEst.visible = this.forceTrue.visible = false;
    this.scene.add(this.forceEst, this.forceTrue);
    this.voxelMesh = null;
    this.ellipsoidMesh = null;
    this.el = (id) => document.getElementById(id);
    const amax = this.el('amax');
    if (amax) amax.textContent = A_MAX.toFixed(0);
  }

  makeVehicle() {
    const g = new THREE.Group();
    const body = new THREE.Mesh(new THREE.BoxGeometry(0.22, 0.22, 0.06), new THREE.MeshLambertMaterial({ color: 0xe8e8e8 }));
    g.add(body);
    const nose = new THREE.Mesh(new THREE.BoxGeometry(0.1, 0.04, 0.04), new THREE.MeshLambertMaterial({ color: 0xff4040 }));
    nose.position.set(0.14, 0, 0);
    g.add(nose);
    const rotor = new THREE.CylinderGeometry(0.1, 0.1, 0.01, 20);
    rotor.rotateX(Math.PI / 2); // disc in the body x-y plane
    const rotorMat = new THREE.MeshLambertMaterial({ color: 0x50a0ff, transparent: true, opacity: 0.7 });
    for (const [x, y] of [[0.16, 0.16], [0.16, -0.16], [-0.16, 0.16], [-0.16, -0.16]]) {
      const r = new THREE.Mesh(rotor, rotorMat);
      r.position.set(x, y, 0.04);
      g.add(r);
    }
    return g;
  }

  hasVehicle() {
    return this.vehicle.visible;
  }
  vehiclePosition() {
    return this.vehicle.position.clone();
  }

  apply(u) {
    const handler = this['on_' + u.type];
    if (!handler) return;
    handler.call(this, u);
    this.counts.updates++;
    this.counts.byType[u.type] = (this.counts.byType[u.type] || 0) + 1;
  }

  clear(name) {
    const g = this.groups[name];
    for (const c of [...g.children]) {
      g.remove(c);
      disposeObject(c);
    }
  }

  on_map(u) {
    const n = u.voxels.length / 3;
    const res = u.resolution;
    if (!this.voxelMesh || this.voxelMesh.userData.capacity < n || this.voxelMesh.userData.res !== res) {
      if (this.voxelMesh) {
        this.groups.map.remove(this.voxelMesh);
        disposeObject(this.voxelMesh);
      }
      const capacity = Math.max(1024, Math.ceil(n * 1.5));
      this.voxelMesh = new THREE.InstancedMesh(
        new THREE.BoxGeometry(res * 0.96, res * 0.96, res * 0.96),
        new THREE.MeshLambertMaterial({ color: 0xffffff }),
        capacity,
      );
      this.voxelMesh.userData = { capacity, res };
      this.voxelMesh.frustumCulled = false;
      this.groups.map.add(this.voxelMesh);
    }
    const m = new THREE.Matrix4();
    const c = new THREE.Color();
    const [x0, y0, z0] = u.min;
    for (let i = 0; i < n; i++) {
      const x = x0 + (u.voxels[3 * i] + 0.5) * res;
      const y = y0 + (u.voxels[3 * i + 1] + 0.5) * res;
      const z = z0 + (u.voxels[3 * i + 2] + 0.5) * res;
      m.makeTranslation(x, y, z);
      this.voxelMesh.setMatrixAt(i, m);
      // Colour by height: ground dark and brown, high obstacles light blue-grey.
      const h = Math.min(1, Math.max(0, z / 3.0));
      c.setHSL(0.09 + 0.45 * h, 0.3 + 0.1 * h, 0.28 + 0.35 * h);
      this.voxelMesh.setColorAt(i, c);
    }
    this.voxelMesh.count = n;
    this.voxelMesh.instanceMatrix.needsUpdate = true;
    if (this.voxelMesh.instanceColor) this.voxelMesh.instanceColor.needsUpdate = true;
    this.counts.voxels = n;
    this.el('mapinfo').textContent = `rev ${u.revision}, ${n} voxels${u.dropped ? ` (+${u.dropped} not drawn)` : ''}`;
  }

  on_pose(u) {
    this.vehicle.position.copy(vec(u.p));
    this.vehicle.quaternion.set(u.q[1], u.q[2], u.q[3], u.q[0]); // wire order w x y z
    this.vehicle.visible = true;
    this.counts.vehicle = true;
    this.stem.visible = u.p[2] > 0.05;
    this.stem.position.set(u.p[0], u.p[1], 0);
    this.stem.scale.set(1, 1, Math.max(0.05, u.p[2]));
    if (u.odom_p && u.source === 'ground_truth') {
      this.estimateMarker.position.copy(vec(u.odom_p));
      this.estimateMarker.visible = true;
    }
    this.el('time').textContent = u.t.toFixed(2);
    this.el('speed').textContent = Math.hypot(...u.v).toFixed(2);
    if (u.a_cmd) this.el('acmd').textContent = fmtVec(u.a_cmd);
    if (u.clearance !== undefined && u.clearance !== null) this.el('clear').textContent = u.clearance.toFixed(3);
    this.placeForces();
  }

  on_trail(u) {
    this.clear('trail');
    const n = u.points.length / 4;
    this.counts.trailPoints = n;
    if (n < 2) return;
    const pos = new Float32Array(3 * n);
    const col = new Float32Array(3 * n);
    const c = new THREE.Color();
    for (let i = 0; i < n; i++) {
      pos.set([u.points[4 * i], u.points[4 * i + 1], u.points[4 * i + 2]], 3 * i);
      rampColour(u.points[4 * i + 3], c);
      col.set([c.r, c.g, c.b], 3 * i);
    }
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    g.setAttribute('color', new THREE.BufferAttribute(col, 3));
    this.groups.trail.add(new THREE.Line(g, new THREE.LineBasicMaterial({ vertexColors: true })));
  }

  on_path(u) {
    this.clear('path');
    const n = u.points.length / 3;
    this.counts.pathPoints = n;
    if (n < 2) return;
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(u.points), 3));
    this.groups.path.add(new THREE.Line(g, new THREE.LineBasicMaterial({ color: 0xffb000 })));
    const dots = new THREE.Points(g.clone(), new THREE.PointsMaterial({ color: 0xffb000, size: 0.06 }));
    this.groups.path.add(dots);
  }

  on_corridor(u) {
    this.clear('corridor');
    const fill = new THREE.MeshBasicMaterial({
      color: 0x3fa7ff,
      transparent: true,
      opacity: 0.1,
      depthWrite: false,
      side: THREE.DoubleSide,
    });
    const edge = new THREE.LineBasicMaterial({ color: 0x3fa7ff, transparent: true, opacity: 0.55 });
    for (const p of u.polytopes) {
      const v = p.vertices;
      const tri = [];
      const seg = [];
      for (const f of p.faces) {
        for (let k = 1; k + 1 < f.length; k++) tri.push(f[0], f[k], f[k + 1]); // convex: fan
        for (let k = 0; k < f.length; k++) seg.push(f[k], f[(k + 1) % f.length]);
      }
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(v), 3));
      g.setIndex(tri);
      this.groups.corridor.add(new THREE.Mesh(g, fill));
      const e = new THREE.BufferGeometry();
      e.setAttribute('position', new THREE.BufferAttribute(new Float32Array(v), 3));
      e.setIndex(seg);
      this.groups.corridor.add(new THREE.LineSegments(e, edge));
    }
    this.counts.polytopes = u.polytopes.length;
  }

  on_prediction(u) {
    this.clear('prediction');
    this.ellipsoidMesh = null;
    const n = u.points.length / 3;
    if (n >= 2) {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(u.points), 3));
      this.groups.prediction.add(new THREE.Line(g, new THREE.LineBasicMaterial({ color: 0xb36bff })));
    }
    const k = u.ellipsoids.length;
    this.counts.ellipsoids = k;
    if (k === 0) return;
    const mesh = new THREE.InstancedMesh(
      new THREE.SphereGeometry(1, 16, 10),
      new THREE.MeshLambertMaterial({ color: 0xb36bff, transparent: true, opacity: 0.18, depthWrite: false }),
      k,
    );
    const m = new THREE.Matrix4();
    const q = new THREE.Quaternion();
    u.ellipsoids.forEach((e, i) => {
      q.set(e.q[1], e.q[2], e.q[3], e.q[0]);
      m.compose(vec(e.c), q, vec(e.r).max(new THREE.Vector3(1e-3, 1e-3, 1e-3)));
      mesh.setMatrixAt(i, m);
    });
    mesh.instanceMatrix.needsUpdate = true;
    mesh.frustumCulled = false;
    this.ellipsoidMesh = mesh;
    this.groups.prediction.add(mesh);
  }

  placeForces() {
    const at = this.vehicle.position;
    for (const [arrow, f] of [[this.forceEst, this.fEst], [this.forceTrue, this.fTrue]]) {
      if (!f) {
        arrow.visible = false;
        continue;
      }
      const v = vec(f);
      const len = v.length() * FORCE_SCALE;
      arrow.visible = len > 1e-3;
      if (!arrow.visible) continue;
      arrow.position.copy(at);
      arrow.setDirection(v.normalize());
      arrow.setLength(len, Math.min(0.25, 0.3 * len), Math.min(0.15, 0.2 * len));
    }
  }

  on_force(u) {
    this.fEst = u.est || null;
    this.fTrue = u.true || null;
    this.el('fest').textContent = u.est ? fmtVec(u.est) + (u.valid ? '' : ' (invalid)') : '-';
    this.el('ftrue').textContent = u.true ? fmtVec(u.true) : '-';
    this.placeForces();
  }

  on_status(u) {
    this.counts.state = u.state;
    this.el('state').textContent = u.state;
    this.el('reason').textContent = u.reason || '';
    if (u.title) {
      this.el('title').textContent = 'gust_viz: ' + u.title;
      document.title = 'gust_viz: ' + u.title;
    }
  }

  on_zones(u) {
    this.clear('zones');
    for (const z of u.zones) {
      const lo = vec(z.min);
      const hi = vec(z.max);
      const size = hi.clone().sub(lo);
      const centre = lo.clone().add(hi).multiplyScalar(0.5);
      const box = new THREE.Mesh(
        new THREE.BoxGeometry(size.x, size.y, size.z),
        new THREE.MeshBasicMaterial({ color: 0x4fc3ff, transparent: true, opacity: 0.05, depthWrite: false }),
      );
      box.position.copy(centre);
      this.groups.zones.add(box);
      const edges = new THREE.LineSegments(
        new THREE.EdgesGeometry(box.geometry),
        new THREE.LineBasicMaterial({ color: 0x4fc3ff, transparent: true, opacity: 0.5 }),
      );
      edges.position.copy(centre);
      this.groups.zones.add(edges);
      const f = vec(z.force);
      if (f.length() > 1e-6) {
        const len = Math.min(0.4 * Math.min(size.x, size.y), 1.5 * f.length());
        // One arrow per zone, in the middle, at 2 m (above most obstacles' middle).
        const a = new THREE.ArrowHelper(f.clone().normalize(), new THREE.Vector3(centre.x, centre.y, 2.5), len, 0x4fc3ff);
        this.groups.zones.add(a);
      }
    }
    this.counts.zones = u.zones.length;
  }

  on_events(u) {
    this.clear('events');
    const list = this.el('events');
    list.innerHTML = '';
    for (const e of u.events.slice(-8).reverse()) {
      const d = document.createElement('div');
      d.className = e.kind;
      d.textContent = `${e.t.toFixed(1)} s ${e.kind}: ${e.description}`;
      list.appendChild(d);
    }
    for (const e of u.events) {
      if (e.kind !== 'COLLISION' && e.kind !== 'GOAL_REACHED') continue;
      const s = new THREE.Mesh(
        new THREE.SphereGeometry(0.12, 12, 8),
        new THREE.MeshBasicMaterial({ color: e.kind === 'COLLISION' ? 0xff3030 : 0x40ff60 }),
      );
      s.position.copy(vec(e.p));
      this.groups.events.add(s);
    }
    this.counts.events = u.events.length;
  }
}
