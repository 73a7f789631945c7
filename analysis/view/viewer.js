// hexclimb 3-D run viewer (three.js r111, inlined by analysis/view.cpp with the run's frames).
// World frame of the simulation: z up, metres.  window.view is the page's small API:
//   view.state(t)  → {t, stage, p:[x,y,z], q:[w,x,y,z]}: the true body pose drawn at time t
//   view.seek(t), view.time(), view.setView('side'|'top'|'pole'|'free'), view.project([x,y,z]) → [px, py]
// With ?selftest in the URL the page checks itself and writes SELFTEST PASS / SELFTEST FAIL: … into #selftest.
// With #t=SECONDS or #stage=NAME it opens at that moment of the run.
(function () {
  'use strict';
  var D = JSON.parse(document.getElementById('run-data').textContent);
  // The kept frames (analysis/view.cpp): per column a scale s, k numbers per frame and the integer
  // differences from the previous frame in d, each a zigzag varint of URL-safe base64 letters (5 bits
  // a letter, low bits first; the letter's sixth bit says another follows).  Decoded into D.t, D.bp,
  // D.q, …: the running sums times the scale, the same doubles as view_frames_from_json in C++.
  // The stage and the feet's contact states are lists of their changes at every step of the run
  // (times in µs as differences, values stage or leg·3 + state), exact between the kept frames.
  var DIGITS = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_', DIGIT = {};
  for (var di = 0; di < 64; ++di) DIGIT[DIGITS.charAt(di)] = di;
  function varints(d, what) {
    var out = [], at = 0;
    while (at < d.length) {
      var z = 0, mult = 1, v;
      do {
        v = DIGIT[d.charAt(at++)];
        if (v === undefined) throw new Error('frame data ' + what + ': a bad letter or a number cut short');
        z += (v & 31) * mult; mult *= 32;
      } while (v & 32);
      out.push(z % 2 ? -(z + 1) / 2 : z / 2);
    }
    return out;
  }
  (function decodeFrames(F) {
    Object.keys(F).forEach(function (key) {
      if (key === 'n' || key === 'changes') return;
      var col = F[key], k = col.k, s = col.s, d = varints(col.d, key), acc = [];
      if (d.length !== F.n * k) throw new Error('frame column ' + key + ': ' + d.length + ' numbers for ' + F.n + ' frames');
      for (var m = 0; m < k; ++m) acc.push(0);
      for (var i = 0; i < d.length; ++i) { acc[i % k] += d[i]; d[i] = acc[i % k] * s; }
      D[key] = d;
    });
    function changes(c, what) {
      var t = varints(c.t, what), v = varints(c.v, what), acc = 0;
      for (var i = 0; i < t.length; ++i) { acc += t[i]; t[i] = acc * F.t.s; }
      return { t: t, v: v };
    }
    D.stageChanges = changes(F.changes.stage, 'stage');
    var c = changes(F.changes.contact, 'contact');
    D.contactChanges = [0, 1, 2, 3, 4, 5].map(function () { return { t: [], v: [] }; });
    for (var i = 0; i < c.t.length; ++i) {
      var leg = D.contactChanges[Math.floor(c.v[i] / 3)];
      leg.t.push(c.t[i]);
      leg.v.push(c.v[i] % 3);
    }
  })(D.frames);
  function changeAt(c, t) {  // the value of the last change at or before t (the first one before it)
    var lo = 0, hi = c.t.length - 1;
    if (hi < 0) return 0;
    if (t < c.t[0]) return c.v[0];
    while (hi > lo) { var mid = (lo + hi + 1) >> 1; if (c.t[mid] <= t) lo = mid; else hi = mid - 1; }
    return c.v[lo];
  }
  var R = D.robot, N = D.t.length, T_END = N ? D.t[N - 1] : 0;
  var $ = function (id) { return document.getElementById(id); };

  $('title').textContent = D.title;
  $('facts').textContent = D.facts.join(' · ');
  $('facts').title = D.facts.join('\n');
  if (D.warning) { $('warning').hidden = false; $('warning').textContent = D.warning; }

  // ------------------------------------------------------------ state at time t
  function frameIndex(t) {  // last frame with D.t[i] <= t
    var lo = 0, hi = N - 1;
    if (t <= D.t[0]) return 0;
    if (t >= D.t[hi]) return hi;
    while (hi - lo > 1) { var mid = (lo + hi) >> 1; if (D.t[mid] <= t) lo = mid; else hi = mid; }
    return lo;
  }
  function lerpArr(a, k, i, j, u) {
    var out = new Array(k);
    for (var c = 0; c < k; ++c) out[c] = a[i * k + c] * (1 - u) + a[j * k + c] * u;
    return out;
  }
  function quatAt(a, i, j, u) {  // normalised lerp on the shorter arc (the kept frames are close enough)
    var q0 = lerpArr(a, 4, i, i, 0), q1 = lerpArr(a, 4, j, j, 0);
    var dot = q0[0] * q1[0] + q0[1] * q1[1] + q0[2] * q1[2] + q0[3] * q1[3], s = dot < 0 ? -1 : 1;
    var q = [0, 1, 2, 3].map(function (c) { return q0[c] * (1 - u) + s * q1[c] * u; });
    var n = Math.hypot(q[0], q[1], q[2], q[3]);
    return q.map(function (x) { return x / n; });
  }
  function bracket(t) {
    var i = frameIndex(t), j = Math.min(i + 1, N - 1);
    var u = j > i && D.t[j] > D.t[i] ? Math.min(1, Math.max(0, (t - D.t[i]) / (D.t[j] - D.t[i]))) : 0;
    return [i, j, u];
  }
  function state(t) {
    var b = bracket(t), i = b[0], j = b[1], u = b[2];
    return { t: t, stage: changeAt(D.stageChanges, t), p: lerpArr(D.bp, 3, i, j, u), q: quatAt(D.bq, i, j, u) };
  }
  function fullState(t) {
    var b = bracket(t), i = b[0], j = b[1], u = b[2], s = state(t);
    s.pp = lerpArr(D.pp, 3, i, j, u);
    s.pq = quatAt(D.pq, i, j, u);
    s.joints = lerpArr(D.q, 18, i, j, u);
    s.feet = [];
    for (var l = 0; l < 6; ++l)
      s.feet.push({ state: changeAt(D.contactChanges[l], t), util: D.fu[i * 6 + l] * (1 - u) + D.fu[j * 6 + l] * u,
                    f: lerpArr(D.ff, 3, i * 6 + l, j * 6 + l, u) });
    return s;
  }

  // Leg forward kinematics, the convention of core/kinematics/leg.cpp (body frame, from the attachment).
  function legFk(side, q) {
    var a = q[0], b = q[1], c = q[2];
    var knee = R.l1 * Math.cos(b), rho = knee + R.l2 * Math.cos(b - c);
    return {
      knee: [knee * Math.sin(a), side * knee * Math.cos(a), R.l1 * Math.sin(b)],
      foot: [rho * Math.sin(a), side * rho * Math.cos(a), R.l1 * Math.sin(b) + R.l2 * Math.sin(b - c)]
    };
  }

  // ------------------------------------------------------------ scene
  var V3 = THREE.Vector3;
  var host = $('scene');
  var renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  host.appendChild(renderer.domElement);
  var scene = new THREE.Scene();
  var BG = 0xf2f4f7;
  scene.background = new THREE.Color(BG);
  // Fixed views (side, top) are orthographic: a drawn shape's centre is the projection of its centre.
  // The free (orbit) and along-the-pole views are perspective.  Each camera has its own orbit controls.
  var persp = new THREE.PerspectiveCamera(35, 1, 0.02, 200), ortho = new THREE.OrthographicCamera(-1, 1, 1, -1, 0.01, 400);
  persp.up.set(0, 0, 1);
  ortho.up.set(0, 0, 1);
  var controlsP = new THREE.OrbitControls(persp, renderer.domElement);
  var controlsO = new THREE.OrbitControls(ortho, renderer.domElement);
  var camera = ortho, controls = controlsO;
  function useCamera(c) {
    camera = c;
    controls = c === ortho ? controlsO : controlsP;
    controlsO.enabled = c === ortho;
    controlsP.enabled = c === persp;
  }
  scene.add(new THREE.HemisphereLight(0xffffff, 0x667080, 0.75));
  var sun = new THREE.DirectionalLight(0xffffff, 0.55);
  sun.position.set(2, -3, 5);
  scene.add(sun);

  function lambert(color, extra) {
    var m = new THREE.MeshLambertMaterial({ color: color });
    if (extra) for (var k in extra) m[k] = extra[k];
    return m;
  }
  // Obstacles.
  var poleAxis = null, sceneBox = new THREE.Box3();
  D.obstacles.forEach(function (o) {
    var c = new V3(o.centre[0], o.centre[1], o.centre[2]), mesh = null;
    var mat = lambert(0xc9b99a, { transparent: true, opacity: 0.92 });
    if (o.kind === 'ground') {
      var g = new THREE.Mesh(new THREE.PlaneGeometry(12, 12), lambert(0xe3e6e9));
      g.position.set(c.x, c.y, c.z - 0.0005);
      scene.add(g);
      var grid = new THREE.GridHelper(12, 48, 0xb0b6bd, 0xcfd4d9);
      grid.rotation.x = Math.PI / 2;
      grid.position.set(c.x, c.y, c.z);
      scene.add(grid);
      return;
    } else if (o.kind === 'cylinder') {
      var geo = new THREE.CylinderGeometry(o.size[0], o.size[0], o.size[2], 64);
      geo.rotateX(Math.PI / 2);
      mesh = new THREE.Mesh(geo, mat);
      mesh.position.set(c.x, c.y, c.z + o.size[2] / 2);
      if (!poleAxis) poleAxis = { x: c.x, y: c.y, r: o.size[0], z0: c.z, z1: c.z + o.size[2] };
    } else if (o.kind === 'box') {
      mesh = new THREE.Mesh(new THREE.BoxGeometry(o.size[0], o.size[1], o.size[2]), mat);
      mesh.position.copy(c);
    } else if (o.kind === 'corner') {  // solid behind two faces at ±θ/2 of the bisector (core/model/obstacles.cpp)
      var L = 3, h = o.heading, th = (o.dihedral === undefined) ? Math.PI / 2 : o.dihedral;
      var shape = new THREE.Shape();  // in the plane, the edge at the origin, the solid towards −heading
      var a1 = h + Math.PI - th / 2, a2 = h + Math.PI + th / 2;
      shape.moveTo(0, 0);
      shape.lineTo(L * Math.cos(a1), L * Math.sin(a1));
      shape.lineTo(L * Math.cos(a2), L * Math.sin(a2));
      shape.lineTo(0, 0);
      mesh = new THREE.Mesh(new THREE.ExtrudeGeometry(shape, { depth: o.size[2], bevelEnabled: false }), mat);
      mesh.position.copy(c);
    }
    if (mesh) {
      mesh.name = 'obstacle:' + o.name;
      scene.add(mesh);
      var edges = new THREE.LineSegments(new THREE.EdgesGeometry(mesh.geometry, 30),
                                         new THREE.LineBasicMaterial({ color: 0x8a7a5a }));
      edges.position.copy(mesh.position); edges.rotation.copy(mesh.rotation);
      scene.add(edges);
      mesh.geometry.computeBoundingBox();
      mesh.updateMatrixWorld();
      sceneBox.union(mesh.geometry.boundingBox.clone().applyMatrix4(mesh.matrixWorld));
    }
  });
  for (var i = 0; i < N; ++i) sceneBox.expandByPoint(new V3(D.bp[3 * i], D.bp[3 * i + 1], D.bp[3 * i + 2]));
  if (sceneBox.isEmpty()) sceneBox.expandByPoint(new V3(0, 0, 0));
  sceneBox.expandByScalar(0.5 * R.a);

  // The robot: body box with its hip housings; thigh and shank capsules; foot balls.
  var bodyMat = lambert(0x2f5f9e);
  var body = new THREE.Group();
  var bodyMesh = new THREE.Mesh(new THREE.BoxGeometry(R.a, R.b, R.c), bodyMat);
  body.add(bodyMesh);
  body.add(new THREE.LineSegments(new THREE.EdgesGeometry(bodyMesh.geometry), new THREE.LineBasicMaterial({ color: 0x11263f })));
  var hipMat = lambert(0x555c66);
  R.attach.forEach(function (a) {
    var h = new THREE.Mesh(new THREE.SphereGeometry(R.hip_radius, 16, 12), hipMat);
    h.position.set(a[0], a[1], a[2]);
    body.add(h);
  });
  scene.add(body);
  var ghost = new THREE.LineSegments(new THREE.EdgesGeometry(new THREE.BoxGeometry(R.a, R.b, R.c)),
                                     new THREE.LineBasicMaterial({ color: 0xff8800, transparent: true, opacity: 0.8 }));
  scene.add(ghost);

  var unitY = new V3(0, 1, 0);
  function Capsule(radius, color) {
    var mat = lambert(color);
    this.cyl = new THREE.Mesh(new THREE.CylinderGeometry(radius, radius, 1, 16, 1, true), mat);
    this.s0 = new THREE.Mesh(new THREE.SphereGeometry(radius, 16, 10), mat);
    this.s1 = new THREE.Mesh(new THREE.SphereGeometry(radius, 16, 10), mat);
    scene.add(this.cyl); scene.add(this.s0); scene.add(this.s1);
  }
  Capsule.prototype.set = function (a, b) {
    var d = new V3().subVectors(b, a), len = d.length();
    this.cyl.position.copy(a).add(b).multiplyScalar(0.5);
    this.cyl.scale.set(1, Math.max(len, 1e-6), 1);
    if (len > 1e-9) this.cyl.quaternion.setFromUnitVectors(unitY, d.divideScalar(len));
    this.s0.position.copy(a); this.s1.position.copy(b);
  };
  var legs = [];
  var footMat = { stance: lambert(0x1f6b35), air: lambert(0x8a9199), slip: new THREE.MeshBasicMaterial({ color: 0xff00ff }) };
  var weight = D.weight_n > 0 ? D.weight_n : 100, forceScale = 0.5 / weight;  // 0.5 m per robot weight
  $('force-scale').textContent = '0.5 m = robot weight ' + weight.toFixed(0) + ' N';
  for (var l = 0; l < 6; ++l) {
    var foot = new THREE.Mesh(new THREE.SphereGeometry(R.foot_radius, 16, 12), footMat.air);
    scene.add(foot);
    var arrow = new THREE.ArrowHelper(new V3(0, 0, 1), new V3(), 0.1, 0x1a9a3a, 0.04, 0.025);
    scene.add(arrow);
    legs.push({ thigh: new Capsule(R.thigh_radius, 0x7b8794), shank: new Capsule(R.shank_radius, 0x9aa5b1), foot: foot, arrow: arrow });
  }
  function utilColor(u) {
    u = Math.max(0, Math.min(1, u || 0));
    var c = new THREE.Color();
    c.setHSL((1 - u) * 0.33, 0.85, 0.42);
    return c;
  }

  var showGhost = true, showForces = true;
  function draw(t) {
    var s = fullState(t);
    body.position.set(s.p[0], s.p[1], s.p[2]);
    body.quaternion.set(s.q[1], s.q[2], s.q[3], s.q[0]);
    body.updateMatrixWorld();
    ghost.visible = showGhost;
    ghost.position.set(s.pp[0], s.pp[1], s.pp[2]);
    ghost.quaternion.set(s.pq[1], s.pq[2], s.pq[3], s.pq[0]);
    var drawnFeet = [];
    for (var l = 0; l < 6; ++l) {
      var k = legFk(R.side[l], s.joints.slice(3 * l, 3 * l + 3));
      var hip = new V3().fromArray(R.attach[l]).applyMatrix4(body.matrixWorld);
      var knee = new V3().fromArray(R.attach[l]).add(new V3().fromArray(k.knee)).applyMatrix4(body.matrixWorld);
      var foot = new V3().fromArray(R.attach[l]).add(new V3().fromArray(k.foot)).applyMatrix4(body.matrixWorld);
      var shank = new V3().subVectors(foot, knee), len = shank.length();
      var keep = len > R.foot_length ? (len - R.foot_length) / len : 0;  // the shank capsule stops at the foot
      legs[l].thigh.set(hip, knee);
      legs[l].shank.set(knee, knee.clone().addScaledVector(shank, keep));
      legs[l].foot.position.copy(foot);
      var f = s.feet[l];
      legs[l].foot.material = f.state === 2 ? footMat.slip : f.state === 1 ? footMat.stance : footMat.air;
      legs[l].foot.scale.setScalar(f.state === 2 ? 1.8 : 1);
      var F = new V3().fromArray(f.f), mag = F.length();
      legs[l].arrow.visible = showForces && f.state > 0 && mag > 1e-3;
      if (legs[l].arrow.visible) {
        legs[l].arrow.position.copy(foot);
        legs[l].arrow.setDirection(F.clone().divideScalar(mag));
        var L = Math.max(mag * forceScale, 0.03);
        legs[l].arrow.setLength(L, Math.min(0.05, 0.35 * L), Math.min(0.03, 0.2 * L));
        legs[l].arrow.setColor(utilColor(f.util));
      }
      drawnFeet.push(foot);
    }
    return { state: s, feet: drawnFeet };
  }

  // ------------------------------------------------------------ cameras
  var viewMode = 'side';
  var aspect = 1;
  function fitDistance(w, h) {
    var fov = persp.fov * Math.PI / 180;
    return 1.1 * Math.max(h / (2 * Math.tan(fov / 2)), w / (2 * Math.tan(fov / 2) * aspect));
  }
  function fitOrtho(w, h) {
    var hh = 0.55 * Math.max(h, w / aspect);
    ortho.left = -hh * aspect; ortho.right = hh * aspect; ortho.top = hh; ortho.bottom = -hh;
    ortho.zoom = 1;
    ortho.updateProjectionMatrix();
  }
  function placeCamera(mode, t) {
    var c = sceneBox.getCenter(new V3()), sz = sceneBox.getSize(new V3());
    if (mode === 'side') {  // looking along +y: x to the right, z up
      useCamera(ortho);
      fitOrtho(sz.x, sz.z);
      ortho.position.set(c.x, c.y - sz.y / 2 - 20, c.z);
      controls.target.copy(c);
    } else if (mode === 'top') {
      useCamera(ortho);
      fitOrtho(sz.x, sz.y);
      ortho.position.set(c.x, c.y - 1e-3, c.z + sz.z / 2 + 20);
      controls.target.copy(c);
    } else if (mode === 'pole' && poleAxis) {  // from the robot's side of the pole, at the body's height, following it
      useCamera(persp);
      var s = state(t), dx = s.p[0] - poleAxis.x, dy = s.p[1] - poleAxis.y, n = Math.hypot(dx, dy) || 1;
      var axis = new V3(poleAxis.x, poleAxis.y, s.p[2]);
      persp.position.set(axis.x + dx / n * (poleAxis.r + 2.2), axis.y + dy / n * (poleAxis.r + 2.2), s.p[2] + 0.6);
      controls.target.copy(axis);
    } else {  // free: a three-quarter view of the whole scene, then orbit
      useCamera(persp);
      var d = fitDistance(Math.max(sz.x, sz.y), sz.z);
      persp.position.set(c.x + 0.55 * d, c.y - 0.75 * d, c.z + 0.4 * d);
      controls.target.copy(c);
    }
    camera.lookAt(controls.target);
    controls.update();
  }
  function setView(mode) {
    viewMode = mode;
    placeCamera(mode, current);
    ['side', 'top', 'pole', 'free'].forEach(function (m) { $('view-' + m).style.fontWeight = m === mode ? '700' : '400'; });
    render();
  }
  if (!poleAxis) { $('view-pole').disabled = true; $('view-pole').title = 'no pole in this scenario'; }
  [controlsP, controlsO].forEach(function (c) {
    c.addEventListener('start', function () {  // the user moves the camera: no fixed view any more
      viewMode = 'custom';
      ['side', 'top', 'pole', 'free'].forEach(function (m) { $('view-' + m).style.fontWeight = '400'; });
    });
    c.addEventListener('change', function () { renderPending = true; });
  });

  function resize() {
    var w = Math.max(200, host.clientWidth), h = Math.max(200, host.clientHeight);
    renderer.setSize(w, h);
    aspect = w / h;
    persp.aspect = aspect;
    persp.updateProjectionMatrix();
    if (viewMode !== 'custom') placeCamera(viewMode, current);
    else if (camera === ortho) {
      var hh = (ortho.top - ortho.bottom) / 2;
      ortho.left = -hh * aspect; ortho.right = hh * aspect;
      ortho.updateProjectionMatrix();
    }
    render();
  }

  // ------------------------------------------------------------ playback and UI
  var current = 0, playing = false, speed = 1, lastWall = null, renderPending = true;
  var scrub = $('scrubber');
  // The scrubber is the clock itself (seconds); the kept frames are as far apart as the motion allows.
  scrub.min = '0';
  scrub.max = String(T_END);
  scrub.step = 'any';
  function render() {
    draw(current);
    renderer.render(scene, camera);
    renderPending = false;
  }
  function showClock() {
    var s = state(current);
    $('time').textContent = current.toFixed(3) + ' s / ' + T_END.toFixed(3) + ' s';
    $('stage').textContent = D.stages[s.stage] || '';
  }
  function seek(t, fromScrubber) {
    current = Math.max(0, Math.min(T_END, t));
    if (!fromScrubber) scrub.value = String(current);
    if (viewMode === 'pole') placeCamera('pole', current);
    showClock();
    render();
  }
  function setPlaying(p) {
    playing = p;
    $('play').textContent = p ? 'pause' : 'play';
    lastWall = null;
  }
  $('play').addEventListener('click', function () {
    if (!playing && current >= T_END) seek(0);
    setPlaying(!playing);
  });
  $('speed').addEventListener('change', function () { speed = parseFloat(this.value); });
  scrub.addEventListener('input', function () { setPlaying(false); seek(parseFloat(this.value) || 0, true); });
  ['side', 'top', 'pole', 'free'].forEach(function (m) { $('view-' + m).addEventListener('click', function () { setView(m); }); });
  $('show-ghost').addEventListener('change', function () { showGhost = this.checked; render(); });
  $('show-forces').addEventListener('change', function () { showForces = this.checked; render(); });

  // Events list: the run's events, then the start of each stage, in time order.
  var items = D.events.map(function (e) {
    var where = (e.leg ? ' leg ' + e.leg : '') + (e.link ? ' ' + e.link : '');
    return { t: e.t, cls: e.failure ? 'failure' : 'event',
             text: e.t.toFixed(3) + ' s  ' + e.kind + ' in ' + e.stage + where + (e.detail ? ': ' + e.detail : '') };
  });
  D.stageChanges.t.forEach(function (t, c) {
    var si = D.stageChanges.v[c];
    items.push({ t: t, cls: 'stage', text: t.toFixed(3) + ' s  stage ' + (D.stages[si] || si) });
  });
  items.sort(function (a, b) { return a.t - b.t || (a.cls === 'stage' ? -1 : 1); });
  items.forEach(function (it) {
    var li = document.createElement('li'), b = document.createElement('button');
    li.className = it.cls;
    b.textContent = it.text;
    b.dataset.t = String(it.t);
    b.addEventListener('click', function () { setPlaying(false); seek(it.t); });
    li.appendChild(b);
    $('events').appendChild(li);
  });

  function tick(now) {
    if (playing) {
      if (lastWall !== null) {
        var t = current + (now - lastWall) / 1000 * speed;
        if (t >= T_END) { t = T_END; setPlaying(false); }
        seek(t);
      }
      lastWall = now;
    } else if (renderPending) render();
    requestAnimationFrame(tick);
  }

  function project(p) {
    var v = new V3(p[0], p[1], p[2]).project(camera);
    var c = renderer.domElement;
    return [(v.x + 1) / 2 * c.width, (1 - v.y) / 2 * c.height];
  }

  // A link opens the view at a moment of the run: view.html#t=142.5 (a time, s) or #stage=onto_top.112
  // (the first frame of that stage), so that a report or a note can point at the moment a run fails.
  // null: no such fragment, or one that names no time or stage of this run.
  function hashTime() {
    var h = decodeURIComponent(location.hash.replace(/^#/, '')), m;
    if ((m = /^t=([-+0-9.eE]+)$/.exec(h))) {
      var t = parseFloat(m[1]);
      return isFinite(t) ? Math.min(Math.max(t, 0), T_END) : null;
    }
    if ((m = /^stage=(.+)$/.exec(h))) {
      var si = D.stages.indexOf(m[1]);
      for (var c = 0; si >= 0 && c < D.stageChanges.t.length; ++c) if (D.stageChanges.v[c] === si) return D.stageChanges.t[c];
    }
    return null;
  }

  window.view = {
    state: state, seek: seek, time: function () { return current; }, setView: setView, project: project,
    frames: N, tEnd: T_END, data: D
  };

  // ------------------------------------------------------------ self-test (?selftest)
  function readCanvas() {
    var gl = renderer.getContext(), w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    var buf = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, buf);
    return { w: w, h: h, px: buf };  // rows bottom-up
  }
  function selftest() {
    var fails = [], notes = [];
    // 0. A page opened with #t= or #stage= shows that moment: the clock and the scrubber at its time.
    if (location.hash) {
      var want = hashTime();
      if (want === null) fails.push('the URL fragment ' + location.hash + ' names no time or stage of this run');
      else {
        var at = parseFloat(scrub.value);
        var stageName = (/^#stage=(.+)$/.exec(decodeURIComponent(location.hash)) || [])[1];
        if (Math.abs(current - want) > 1e-9 || !(Math.abs(at - want) <= 0.5 / D.hz + 1e-9) ||
            $('time').textContent.indexOf(want.toFixed(3) + ' s') !== 0 ||
            (stageName !== undefined && $('stage').textContent !== stageName))
          fails.push('opened with ' + location.hash + ' at ' + current + ' s (scrubber ' + at + ' s, clock "' +
                     $('clock').textContent + '"), not at ' + want + ' s');
        notes.push('opened at ' + want.toFixed(3) + ' s as ' + location.hash + ' says');
      }
    }
    // 1. Every resource inline, no resource fetched; but a view of a report folder loads the folder's one
    //    shared three.js from beside it (<script src=... data-shared>, a plain file name, no folder).
    var shared = document.querySelectorAll('script[src][data-shared]'), sharedNames = [];
    for (var si = 0; si < shared.length; ++si) {
      var src = shared[si].getAttribute('src');
      if (!/^[A-Za-z0-9_.-]+\.js$/.test(src)) fails.push('shared script ' + src + ' is not a file beside the page');
      sharedNames.push(src);
    }
    if (shared.length) notes.push('three.js shared from ' + sharedNames.join(', ') + ' beside the page');
    var ext = document.querySelectorAll('script[src]:not([data-shared]),link[href],img[src],iframe[src],source[src],object[data]');
    if (ext.length) fails.push(ext.length + ' element(s) load an external resource');
    var res = performance.getEntriesByType('resource').filter(function (r) {
      return !sharedNames.some(function (n) { return r.name.slice(-(n.length + 1)) === '/' + n; });
    });
    if (res.length) fails.push('network requests: ' + res.map(function (r) { return r.name; }).join(', '));
    if (typeof THREE === 'undefined') fails.push('three.js is not loaded');
    if (!N) { fails.push('the run has no frames'); return finish(fails, notes); }
    var gl = renderer.getContext();
    if (!gl) { fails.push('no WebGL context'); return finish(fails, notes); }

    // 2. The canvas is not blank.
    setView('side');
    seek(0);
    var a = readCanvas(), bg = new THREE.Color(BG), colours = {}, nonBg = 0;
    for (var i = 0; i < a.px.length; i += 4) {
      var r = a.px[i], g = a.px[i + 1], b = a.px[i + 2];
      if (Math.abs(r - bg.r * 255) + Math.abs(g - bg.g * 255) + Math.abs(b - bg.b * 255) > 12) ++nonBg;
      colours[(r >> 3) + ',' + (g >> 3) + ',' + (b >> 3)] = 1;
    }
    var nColours = Object.keys(colours).length;
    if (nonBg < 0.005 * a.w * a.h || nColours < 8)
      fails.push('canvas looks blank (' + nonBg + ' non-background pixels, ' + nColours + ' colours)');
    notes.push('canvas ' + a.w + 'x' + a.h + ', ' + nonBg + ' drawn pixels, ' + nColours + ' colours');

    // 3. Two frames at different times differ where the robot moved.
    var far = 0, far_t = 0, s0 = state(0);
    for (var k = 0; k < N; ++k) {
      var d = Math.hypot(D.bp[3 * k] - s0.p[0], D.bp[3 * k + 1] - s0.p[1], D.bp[3 * k + 2] - s0.p[2]);
      if (d > far) { far = d; far_t = D.t[k]; }
    }
    if (far < 0.02) notes.push('the body moves less than 2 cm: frame difference not checked');
    else {
      // Screen rectangle of the body box (its corners projected) at both times, 10 px margin.
      var rect = [1e9, 1e9, -1e9, -1e9];
      [0, far_t].forEach(function (t) {
        draw(t);
        for (var cx = -1; cx <= 1; cx += 2) for (var cy = -1; cy <= 1; cy += 2) for (var cz = -1; cz <= 1; cz += 2) {
          var w = new V3(cx * R.a / 2, cy * R.b / 2, cz * R.c / 2).applyMatrix4(body.matrixWorld), p = project([w.x, w.y, w.z]);
          rect = [Math.min(rect[0], p[0] - 10), Math.min(rect[1], p[1] - 10), Math.max(rect[2], p[0] + 10), Math.max(rect[3], p[1] + 10)];
        }
      });
      seek(far_t);
      var c = readCanvas(), inside = 0, area = 0;
      for (var y = 0; y < a.h; ++y)
        for (var x = 0; x < a.w; ++x) {
          var yy = a.h - 1 - y, o = (y * a.w + x) * 4;  // canvas row y (bottom-up) is screen row yy
          if (x < rect[0] || x > rect[2] || yy < rect[1] || yy > rect[3]) continue;
          ++area;
          if (Math.abs(a.px[o] - c.px[o]) + Math.abs(a.px[o + 1] - c.px[o + 1]) + Math.abs(a.px[o + 2] - c.px[o + 2]) > 30) ++inside;
        }
      if (inside < Math.max(50, 0.05 * area))
        fails.push('frames at 0 s and ' + far_t.toFixed(3) + ' s do not differ where the body moved (' + inside + ' of ' + area + ' pixels)');
      notes.push('t=0 vs t=' + far_t.toFixed(3) + ' s (body moved ' + far.toFixed(3) + ' m): ' + inside + ' of ' + area + ' pixels changed where the body moved');
    }

    // 4. Jumping to a known event sets the scrubber to its time.
    var btns = document.querySelectorAll('#events li.event button, #events li.failure button');
    if (!btns.length) btns = document.querySelectorAll('#events li button');
    var btn = btns[btns.length - 1];
    if (!btn) fails.push('the events list is empty');
    else {
      seek(0);
      btn.click();
      var te = parseFloat(btn.dataset.t), ts = parseFloat(scrub.value);
      if (Math.abs(current - te) > 1e-9 || !(Math.abs(ts - te) <= 0.5 / D.hz + 1e-9))
        fails.push('event at ' + te + ' s: scrubber at ' + ts + ' s, view at ' + current + ' s');
      notes.push('event "' + btn.textContent.slice(0, 60) + '" → scrubber ' + ts.toFixed(4) + ' s');
    }

    // 5. view.state(t) at the ends equals the run's body_initial and body_final (1 mm).
    var dist = function (p, q) { return Math.hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]); };
    var e0 = dist(state(0).p, D.body_initial), e1 = dist(state(T_END).p, D.body_final);
    if (!(e0 <= 1e-3)) fails.push('state(0) is ' + (e0 * 1000).toFixed(2) + ' mm from body_initial');
    if (!(e1 <= 1e-3)) fails.push('state(end) is ' + (e1 * 1000).toFixed(2) + ' mm from body_final');
    notes.push('state vs body_initial ' + (e0 * 1000).toFixed(3) + ' mm, vs body_final ' + (e1 * 1000).toFixed(3) + ' mm');

    // 6. The drawn feet (leg FK of the recorded joint angles) stand where the simulation put them (2 mm),
    //    at the frames the page carries the simulated feet of (D.feet_check, about 50).
    var worst = 0, FC = D.feet_check;
    if (!FC || !FC.i.length) fails.push('the page carries no simulated feet to check the drawn ones against');
    for (var ci = 0; FC && ci < FC.i.length; ++ci) {
      var dr = draw(D.t[FC.i[ci]]);
      for (var l = 0; l < 6; ++l) worst = Math.max(worst, dr.feet[l].distanceTo(new V3().fromArray(FC.p.slice((ci * 6 + l) * 3, (ci * 6 + l) * 3 + 3))));
    }
    if (!(worst <= 2e-3)) fails.push('drawn feet up to ' + (worst * 1000).toFixed(2) + ' mm from the simulated feet');
    notes.push('drawn feet within ' + (worst * 1000).toFixed(3) + ' mm of the simulated ones');

    // 7. The side camera's projection of state(t) lands on the drawn body's centre (3 px):
    //    the body alone in flat red on black, centroid of its pixels.
    setView('side');
    var hidden = [];
    scene.traverse(function (o) { if ((o.isMesh || o.isLine) && o !== bodyMesh && o.visible) { hidden.push(o); o.visible = false; } });
    var keepMat = bodyMesh.material;
    bodyMesh.material = new THREE.MeshBasicMaterial({ color: 0xff0000 });
    scene.background = new THREE.Color(0x000000);
    [0, T_END / 2, T_END].forEach(function (t) {
      seek(t);
      hidden.forEach(function (o) { o.visible = false; });
      ghost.visible = false;
      legs.forEach(function (g) { g.arrow.visible = false; });
      renderer.render(scene, camera);
      var img = readCanvas(), sx = 0, sy = 0, n = 0;
      for (var y = 0; y < img.h; ++y)
        for (var x = 0; x < img.w; ++x) {
          var o = (y * img.w + x) * 4;
          if (img.px[o] > 128 && img.px[o + 1] < 64) { sx += x + 0.5; sy += img.h - y - 0.5; ++n; }
        }
      var p = project(state(t).p);
      if (n < 20) { fails.push('body not visible from the side camera at ' + t.toFixed(3) + ' s (' + n + ' pixels)'); return; }
      var err = Math.hypot(sx / n - p[0], sy / n - p[1]);
      if (!(err <= 3)) fails.push('at ' + t.toFixed(3) + ' s the projected body centre is ' + err.toFixed(2) + ' px from the drawn one');
      notes.push('t=' + t.toFixed(3) + ' s: projection ' + err.toFixed(2) + ' px from the drawn centre (' + n + ' px)');
    });
    hidden.forEach(function (o) { o.visible = true; });
    bodyMesh.material = keepMat;
    scene.background = new THREE.Color(BG);
    seek(0);

    // 8. No console error nor uncaught exception so far.
    if (window.__viewErrors.length) fails.push('console errors: ' + window.__viewErrors.join(' | '));
    return finish(fails, notes);
  }
  function finish(fails, notes) {
    var el = $('selftest');
    el.textContent = (fails.length ? 'SELFTEST FAIL: ' + fails.join('; ') : 'SELFTEST PASS') + ' — ' + notes.join('; ');
    el.dataset.result = fails.length ? 'fail' : 'pass';
  }

  // ?probe: the poses the page draws at the times a test lists in <script type="application/json"
  // id="probe-times"> (tests/view.test.sh compares them with the run's --trace), written as JSON into
  // a pre element #probe: per time [t, body x, y, z, qw, qx, qy, qz, then x, y, z of each drawn foot,
  // the stage's name, each foot's state (0 air, 1 contact, 2 sliding)].
  function probe() {
    var el = $('probe-times'), rows = [], r7 = function (x) { return Math.round(x * 1e7) / 1e7; };
    if (!el) return;
    JSON.parse(el.textContent).forEach(function (t) {
      var d = draw(t), row = [t].concat(d.state.p.map(r7), d.state.q.map(r7));
      d.feet.forEach(function (f) { row.push(r7(f.x), r7(f.y), r7(f.z)); });
      row.push(D.stages[d.state.stage]);
      d.state.feet.forEach(function (f) { row.push(f.state); });
      rows.push(row);
    });
    var out = document.createElement('pre');
    out.id = 'probe';
    out.textContent = JSON.stringify(rows);
    document.body.appendChild(out);
  }

  window.addEventListener('resize', resize);
  window.addEventListener('hashchange', function () {
    var t = hashTime();
    if (t !== null) { setPlaying(false); seek(t); }
  });
  resize();
  setView('side');
  var opened = hashTime();
  seek(opened !== null ? opened : 0);
  requestAnimationFrame(tick);
  if (/[?&]selftest\b/.test(location.search)) {
    try { selftest(); } catch (e) { finish(['self-test threw: ' + e], []); }
    seek(opened !== null ? opened : 0);
  }
  if (/[?&]probe\b/.test(location.search)) { probe(); seek(opened !== null ? opened : 0); }
})();
