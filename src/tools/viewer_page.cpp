#include "tools/viewer_page.h"

namespace sinew {

namespace {

// The page. Its script reads the frames from the JSON block and only draws: every pose and
// path point was computed by Sinew. URL parameters: t (show this time), ui=0 (no controls),
// marker=NAME (draw that marker large, green and on top), wraps=1 (show wrap surfaces).
// The page reports itself in #status (JSON) and in its title, for headless checks.
const char *const kPageHead = R"PAGE(<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>sinew view</title>
<style>
html,body{margin:0;height:100%;overflow:hidden;background:#1e2228;font:13px sans-serif;color:#ddd}
#view{position:absolute;left:0;top:0;width:100%;height:calc(100% - 150px);display:block}
#view.full{height:100%}
#clock{position:absolute;left:10px;top:8px;font-size:15px;pointer-events:none}
#panel{position:absolute;left:0;right:0;bottom:0;height:150px;box-sizing:border-box;overflow:hidden;
background:#101216;padding:6px 10px}
#bar{display:flex;gap:8px;align-items:center}
#scrub{flex:1}
#plot{width:100%;height:110px;display:block;margin-top:4px;cursor:crosshair}
#status{display:none}
button,select{background:#333;color:#ddd;border:1px solid #555;border-radius:3px;padding:2px 6px}
</style></head><body>
<canvas id="view"></canvas>
<div id="clock"></div>
<div id="panel"><div id="bar">
<button id="play">Play</button>
<label>speed <select id="speed"><option>0.1</option><option>0.25</option><option>0.5</option>
<option selected>1</option><option>2</option><option>4</option></select></label>
<input id="scrub" type="range" min="0" max="0" step="1" value="0">
<span id="time"></span>
<label>plot <select id="column"></select></label>
<label><input id="wraps" type="checkbox">wrap surfaces</label>
</div><canvas id="plot"></canvas></div>
<div id="status"></div>
<script>
/*SINEW_THREE_JS*/
</script>
<script>
/*SINEW_ORBIT_CONTROLS*/
</script>
<script type="application/json" id="sinew-data">/*SINEW_DATA*/</script>
)PAGE";

const char *const kPageScript = R"PAGE(<script>
(function () {
  'use strict';
  var status = {ok: false, errors: [], frame: -1, time: null, muscle_colors: {}};
  function report() {
    document.getElementById('status').textContent = JSON.stringify(status);
    document.title = (status.title ? status.title + ' | ' : '') +
        (status.errors.length ? 'sinew view: error: ' + status.errors[0]
                              : (status.ok ? 'sinew view: ok' : 'sinew view: loading'));
  }
  window.addEventListener('error', function (e) { status.errors.push(String(e.message)); report(); });
  var consoleError = console.error;
  console.error = function () {
    status.errors.push(Array.prototype.join.call(arguments, ' '));
    report();
    consoleError.apply(console, arguments);
  };
  try {
    start();
    status.ok = true;
  } catch (e) {
    status.errors.push(String(e && e.message ? e.message : e));
  }
  report();

  // Activation 0 -> blue, `top` (the file's largest) -> red, linearly in each channel; grey
  // when the file has none.
  function activationColor(a, top) {
    if (!(a >= 0)) return [0.55, 0.55, 0.55];
    a = Math.min(1, a / top);
    var lo = [0.10, 0.30, 0.95], hi = [0.95, 0.10, 0.10];
    return [0, 1, 2].map(function (k) { return lo[k] + a * (hi[k] - lo[k]); });
  }
  function hex(c) {
    return '#' + c.map(function (v) {
      var s = Math.round(255 * v).toString(16);
      return s.length < 2 ? '0' + s : s;
    }).join('');
  }

  function start() {
    var D = JSON.parse(document.getElementById('sinew-data').textContent);
    status.title = D.title;
    var params = new URLSearchParams(location.search);
    var showUi = params.get('ui') !== '0';
    var highlight = params.get('marker');
    document.getElementById('panel').style.display = showUi ? '' : 'none';
    var canvas = document.getElementById('view');
    if (!showUi) canvas.className = 'full';  // else the 150 px panel sits below the view
    var renderer = new THREE.WebGLRenderer({canvas: canvas, antialias: true,
                                            preserveDrawingBuffer: true});
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(canvas.clientWidth, canvas.clientHeight, false);
    var scene = new THREE.Scene();
    scene.background = new THREE.Color(0x1e2228);
    var C = D.camera;
    var camera = new THREE.PerspectiveCamera(C.fov, canvas.clientWidth / canvas.clientHeight,
                                             C.near, C.far);
    camera.up.set(C.up[0], C.up[1], C.up[2]);
    camera.position.set(C.position[0], C.position[1], C.position[2]);
    camera.lookAt(new THREE.Vector3(C.target[0], C.target[1], C.target[2]));
    scene.add(new THREE.HemisphereLight(0xffffff, 0x404040, 0.75));
    var sun = new THREE.DirectionalLight(0xffffff, 0.55);
    sun.position.set(0.3, 1, 1);
    camera.add(sun);
    scene.add(camera);
    function render() { renderer.render(scene, camera); }
    var target = new THREE.Vector3(C.target[0], C.target[1], C.target[2]);
    if (THREE.OrbitControls) {
      var controls = new THREE.OrbitControls(camera, canvas);
      controls.target.copy(target);
      controls.update();
      controls.addEventListener('change', render);
    } else {
      orbitPanZoom(camera, canvas, target, render);
    }

    // Bodies: one group each, posed every frame.
    var geometries = {};
    function meshGeometry(i) {
      if (geometries[i]) return geometries[i];
      var m = D.meshes[i], g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(m.points), 3));
      g.setIndex(new THREE.BufferAttribute(m.points.length / 3 > 65535
          ? new Uint32Array(m.triangles) : new Uint16Array(m.triangles), 1));
      g.computeVertexNormals();
      return (geometries[i] = g);
    }
    function place(obj, part) {
      if (part.pos) obj.position.set(part.pos[0], part.pos[1], part.pos[2]);
      if (part.quat) obj.quaternion.set(part.quat[0], part.quat[1], part.quat[2], part.quat[3]);
      return obj;
    }
    function between(from, to, radius, material) {
      var a = new THREE.Vector3().fromArray(from), b = new THREE.Vector3().fromArray(to);
      var g = new THREE.Group(), len = a.distanceTo(b);
      var rod = new THREE.Mesh(new THREE.CylinderBufferGeometry(radius, radius, len, 16), material);
      rod.position.copy(a).add(b).multiplyScalar(0.5);
      rod.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), b.clone().sub(a).normalize());
      g.add(rod);
      [a, b].forEach(function (p) {
        var cap = new THREE.Mesh(new THREE.SphereBufferGeometry(radius, 16, 8), material);
        cap.position.copy(p);
        g.add(cap);
      });
      return g;
    }
    function bodyPart(part) {
      var color = part.color ? new THREE.Color(part.color[0], part.color[1], part.color[2])
                             : new THREE.Color(0.85, 0.82, 0.72);
      var opacity = part.opacity === undefined ? 1 : part.opacity;
      var mat = new THREE.MeshLambertMaterial({color: color, transparent: opacity < 1,
                                               opacity: opacity, side: THREE.DoubleSide});
      var s = part.size || [0, 0, 0], obj;
      if (part.shape === 'capsule') return between(part.from, part.to, part.radius, mat);
      if (part.shape === 'mesh') obj = new THREE.Mesh(meshGeometry(part.mesh), mat);
      else if (part.shape === 'sphere') obj = new THREE.Mesh(new THREE.SphereBufferGeometry(s[0], 20, 12), mat);
      else if (part.shape === 'cylinder') obj = new THREE.Mesh(new THREE.CylinderBufferGeometry(s[0], s[0], 2 * s[1], 20), mat);
      else if (part.shape === 'brick') obj = new THREE.Mesh(new THREE.BoxBufferGeometry(2 * s[0], 2 * s[1], 2 * s[2]), mat);
      else if (part.shape === 'ellipsoid') {
        obj = new THREE.Mesh(new THREE.SphereBufferGeometry(1, 20, 12), mat);
        obj.scale.set(s[0], s[1], s[2]);
      } else return new THREE.Group();
      if (part.scale) obj.scale.multiply(new THREE.Vector3(part.scale[0], part.scale[1], part.scale[2]));
      return place(obj, part);
    }
    var bodies = D.bodies.map(function (b) {
      var g = new THREE.Group();
      b.parts.forEach(function (p) { g.add(bodyPart(p)); });
      scene.add(g);
      return g;
    });
    var jointMat = new THREE.MeshLambertMaterial({color: 0xe0c040});
    D.joints.forEach(function (j) {
      var s = new THREE.Mesh(new THREE.SphereBufferGeometry(0.008, 12, 8), jointMat);
      s.position.fromArray(j.pos);
      bodies[j.body].add(s);
    });
    D.markers.forEach(function (m) {
      var hot = m.name === highlight;
      var mat = new THREE.MeshBasicMaterial({color: hot ? 0x00ff00 : 0xff66cc, depthTest: !hot});
      var s = new THREE.Mesh(new THREE.SphereBufferGeometry(hot ? 0.01 : 0.006, 16, 10), mat);
      if (hot) s.renderOrder = 10;
      s.position.fromArray(m.pos);
      bodies[m.body].add(s);
    });
    var wrapMat = new THREE.MeshLambertMaterial({color: 0x60a0ff, transparent: true, opacity: 0.3});
    var wraps = D.wraps.map(function (w) {
      var g;
      if (w.type === 'cylinder') {
        g = new THREE.CylinderBufferGeometry(w.radius, w.radius, w.length, 24);
        g.rotateX(Math.PI / 2);  // OpenSim's cylinder axis is z
      } else if (w.type === 'torus') {
        g = new THREE.TorusBufferGeometry(w.radius, 0.2 * w.radius, 8, 24);
      } else {
        g = new THREE.SphereBufferGeometry(1, 20, 12);
      }
      var obj = place(new THREE.Mesh(g, wrapMat), w);
      if (w.type === 'ellipsoid') obj.scale.fromArray(w.dimensions);
      if (w.type === 'sphere') obj.scale.set(w.radius, w.radius, w.radius);
      obj.visible = false;
      bodies[w.body].add(obj);
      return obj;
    });
    var wrapBox = document.getElementById('wraps');
    wrapBox.checked = params.get('wraps') === '1';
    function showWraps() {
      wraps.forEach(function (w) { w.visible = wrapBox.checked; });
      render();
    }
    wrapBox.addEventListener('change', showWraps);
    wraps.forEach(function (w) { w.visible = wrapBox.checked; });

    // Muscles: a pool of unit tubes and joints per muscle, fitted to each frame's polyline.
    var tube = new THREE.CylinderBufferGeometry(1, 1, 1, 10);
    var knot = new THREE.SphereBufferGeometry(1, 10, 6);
    var radius = 0.004, up = new THREE.Vector3(0, 1, 0);
    var muscles = D.muscles.map(function (m, i) {
      var most = 0;
      D.frames.forEach(function (f) { most = Math.max(most, f.paths[i].length / 3); });
      var mat = new THREE.MeshBasicMaterial({color: 0x888888});
      var pieces = [], knots = [];
      for (var k = 0; k < most; ++k) {
        if (k + 1 < most) pieces.push(new THREE.Mesh(tube, mat));
        knots.push(new THREE.Mesh(knot, mat));
      }
      pieces.concat(knots).forEach(function (o) { scene.add(o); });
      return {name: m.name, mat: mat, pieces: pieces, knots: knots};
    });
    var forceMax = 0;
    D.frames.forEach(function (f) {
      f.arrows.forEach(function (a) { forceMax = Math.max(forceMax, Math.hypot(a[3], a[4], a[5])); });
    });
    var arrows = D.arrows.map(function () {
      var h = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.1, 0x40e040);
      scene.add(h);
      return h;
    });

    var a = new THREE.Vector3(), b = new THREE.Vector3();
    var frame = 0, times = D.times;
    function setFrame(k) {
      frame = Math.max(0, Math.min(times.length - 1, k));
      var f = D.frames[frame];
      bodies.forEach(function (g, i) {
        var p = f.poses.slice(7 * i, 7 * i + 7);
        g.position.set(p[0], p[1], p[2]);
        g.quaternion.set(p[3], p[4], p[5], p[6]);
      });
      muscles.forEach(function (m, i) {
        var pts = f.paths[i], n = pts.length / 3;
        var c = activationColor(f.activations[i], D.activation_max);
        m.mat.color.setRGB(c[0], c[1], c[2]);
        status.muscle_colors[m.name] = hex(c);
        m.knots.forEach(function (o, k) {
          o.visible = k < n;
          if (o.visible) {
            o.position.set(pts[3 * k], pts[3 * k + 1], pts[3 * k + 2]);
            o.scale.set(radius, radius, radius);
          }
        });
        m.pieces.forEach(function (o, k) {
          o.visible = k + 1 < n;
          if (!o.visible) return;
          a.set(pts[3 * k], pts[3 * k + 1], pts[3 * k + 2]);
          b.set(pts[3 * k + 3], pts[3 * k + 4], pts[3 * k + 5]);
          var len = a.distanceTo(b);
          o.position.copy(a).add(b).multiplyScalar(0.5);
          if (len > 0) o.quaternion.setFromUnitVectors(up, b.clone().sub(a).divideScalar(len));
          o.scale.set(radius, Math.max(len, 1e-9), radius);
        });
      });
      arrows.forEach(function (h, i) {
        var v = f.arrows[i], force = new THREE.Vector3(v[3], v[4], v[5]), size = force.length();
        h.visible = size > 1e-9 && forceMax > 0;
        if (!h.visible) return;
        h.position.set(v[0], v[1], v[2]);
        h.setDirection(force.divideScalar(size));
        var len = 0.3 * size / forceMax;
        h.setLength(len, Math.min(0.05, 0.3 * len), Math.min(0.025, 0.15 * len));
      });
      var label = 't = ' + times[frame].toFixed(3) + ' s';
      document.getElementById('clock').textContent = D.title + '   ' + label +
          (muscles.length ? '   activation: blue 0 .. red ' + D.activation_max.toPrecision(3) : '');
      document.getElementById('time').textContent = label;
      document.getElementById('scrub').value = frame;
      status.frame = frame;
      status.time = times[frame];
      drawPlot();
      render();
      report();
    }
    function frameAt(t) {  // the frame nearest to t
      var lo = 0, hi = times.length - 1;
      while (hi - lo > 1) {
        var mid = (lo + hi) >> 1;
        if (times[mid] <= t) lo = mid; else hi = mid;
      }
      return Math.abs(times[hi] - t) < Math.abs(t - times[lo]) ? hi : lo;
    }

    // Controls: play, pause, speed, scrub.
    var scrub = document.getElementById('scrub');
    scrub.max = times.length - 1;
    scrub.addEventListener('input', function () { stop(); setFrame(parseInt(scrub.value, 10)); });
    var playing = false, last = 0, clockTime = 0, playButton = document.getElementById('play');
    var speed = document.getElementById('speed');
    function stop() { playing = false; playButton.textContent = 'Play'; }
    function tick(now) {
      if (!playing) return;
      clockTime += (now - last) / 1000 * parseFloat(speed.value);
      last = now;
      if (clockTime > times[times.length - 1]) clockTime = times[0];
      setFrame(frameAt(clockTime));
      requestAnimationFrame(tick);
    }
    playButton.addEventListener('click', function () {
      if (playing) return stop();
      playing = true;
      playButton.textContent = 'Pause';
      clockTime = frame + 1 < times.length ? times[frame] : times[0];
      last = performance.now();
      requestAnimationFrame(tick);
    });

    // The plot of a chosen column, its cursor at the frame's time; a click seeks there.
    var plot = document.getElementById('plot'), select = document.getElementById('column');
    D.columns.labels.forEach(function (l, i) {
      var o = document.createElement('option');
      o.value = i;
      o.textContent = l;
      select.appendChild(o);
    });
    select.addEventListener('change', function () { drawPlot(); });
    function drawPlot() {
      if (!showUi || D.columns.labels.length === 0) return;
      var w = plot.clientWidth, h = plot.clientHeight;
      plot.width = w;
      plot.height = h;
      var g = plot.getContext('2d'), v = D.columns.values[parseInt(select.value, 10) || 0];
      var lo = Infinity, hi = -Infinity;
      v.forEach(function (y) { if (isFinite(y)) { lo = Math.min(lo, y); hi = Math.max(hi, y); } });
      if (!(hi > lo)) { hi = lo + 1; lo -= 1; }
      var t0 = times[0], t1 = times[times.length - 1] > t0 ? times[times.length - 1] : t0 + 1;
      var X = function (t) { return 50 + (w - 60) * (t - t0) / (t1 - t0); };
      var Y = function (y) { return h - 14 - (h - 24) * (y - lo) / (hi - lo); };
      g.fillStyle = '#15171b';
      g.fillRect(0, 0, w, h);
      g.strokeStyle = '#7fb0ff';
      g.beginPath();
      v.forEach(function (y, i) { if (i) g.lineTo(X(times[i]), Y(y)); else g.moveTo(X(times[i]), Y(y)); });
      g.stroke();
      g.fillStyle = '#aaa';
      g.fillText(hi.toPrecision(4), 2, 12);
      g.fillText(lo.toPrecision(4), 2, h - 14);
      g.fillText(t0.toFixed(2) + ' s', 50, h - 2);
      g.fillText(t1.toFixed(2) + ' s', w - 50, h - 2);
      g.strokeStyle = '#ffcc44';
      g.beginPath();
      g.moveTo(X(times[frame]), 0);
      g.lineTo(X(times[frame]), h - 12);
      g.stroke();
      g.fillText(v[frame].toPrecision(5), Math.min(X(times[frame]) + 4, w - 60), 12);
      plot.onclick = function (e) {
        stop();
        setFrame(frameAt(t0 + (e.offsetX - 50) / (w - 60) * (t1 - t0)));
      };
    }
    window.addEventListener('resize', function () {
      status.canvas = [canvas.clientWidth, canvas.clientHeight];
      renderer.setSize(canvas.clientWidth, canvas.clientHeight, false);
      camera.aspect = canvas.clientWidth / canvas.clientHeight;
      camera.updateProjectionMatrix();
      setFrame(frame);
    });
    status.canvas = [canvas.clientWidth, canvas.clientHeight];
    var t = parseFloat(params.get('t'));
    setFrame(isFinite(t) ? frameAt(t) : 0);
  }

  // Orbit (left drag), pan (right drag or shift), zoom (wheel) about a target, for builds of
  // three.js without OrbitControls.
  function orbitPanZoom(camera, canvas, target, render) {
    var drag = null;
    canvas.addEventListener('contextmenu', function (e) { e.preventDefault(); });
    canvas.addEventListener('mousedown', function (e) {
      drag = {x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey};
    });
    window.addEventListener('mouseup', function () { drag = null; });
    window.addEventListener('mousemove', function (e) {
      if (!drag) return;
      var dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      drag.x = e.clientX;
      drag.y = e.clientY;
      var offset = camera.position.clone().sub(target);
      if (drag.pan) {
        var scale = offset.length() / canvas.clientHeight;
        var right = new THREE.Vector3().setFromMatrixColumn(camera.matrix, 0);
        var upv = new THREE.Vector3().setFromMatrixColumn(camera.matrix, 1);
        var move = right.multiplyScalar(-dx * scale).add(upv.multiplyScalar(dy * scale));
        target.add(move);
        camera.position.add(move);
      } else {
        var q = new THREE.Quaternion().setFromAxisAngle(camera.up, -dx * 0.01);
        var side = new THREE.Vector3().crossVectors(camera.up, offset).normalize();
        q.multiply(new THREE.Quaternion().setFromAxisAngle(side, dy * 0.01));
        offset.applyQuaternion(q);
        camera.position.copy(target).add(offset);
      }
      camera.lookAt(target);
      render();
    });
    canvas.addEventListener('wheel', function (e) {
      e.preventDefault();
      var offset = camera.position.clone().sub(target);
      offset.multiplyScalar(e.deltaY > 0 ? 1.1 : 1 / 1.1);
      camera.position.copy(target).add(offset);
      camera.lookAt(target);
      render();
    }, {passive: false});
  }
})();
</script>
</body></html>
)PAGE";

}  // namespace

std::string viewer_page_template() {
    return std::string(kPageHead) + kPageScript;
}

}  // namespace sinew
