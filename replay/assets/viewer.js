// skyarm's replay renderer: WebGL 1 with one lit shader, meshes made here (cylinder, cone,
// sphere), an orbit camera, linked 2D traces. The data (skyarm-replay's scene.rs) gives every
// pose in W per frame; this file only draws. Rotations arrive row-major (R[i][k] at 3 i + k),
// WebGL matrices are column-major.
"use strict";
(function () {
  const errors = [];
  window.addEventListener("error", (e) => errors.push(String(e.message)));

  const data = JSON.parse(document.getElementById("skyarm-data").textContent);
  const frames = data.t.length;
  const nu = data.geometry.rotors.length;
  const points = data.chain.length / (3 * frames);
  const reach = data.geometry.reach > 0 ? data.geometry.reach : 0.3;
  // Colours (0-255). The browser test finds the base and the clamped colour by these.
  const COLOURS = {
    base: [40, 110, 230],
    clamped: [230, 30, 30],
    thrust: [245, 200, 40],
    disc: [70, 70, 80],
    link: [150, 155, 165],
    joint: [95, 100, 110],
    effector: [30, 30, 30],
    axisX: [240, 130, 30],
    axisY: [60, 170, 60],
    axisZ: [50, 80, 200],
    desired: [40, 170, 80],
    path: [150, 210, 165],
    trail: [120, 60, 160],
    obstacle: [175, 175, 175],
    grid: [215, 215, 215],
  };
  const rgb = (c) => c.map((v) => v / 255);

  // ---- small vector and matrix helpers -------------------------------------------------
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const norm = (a) => Math.sqrt(dot(a, a));
  const unit = (a) => scale(a, 1 / (norm(a) || 1));
  // Column k of a row-major rotation.
  const column = (r, k) => [r[k], r[3 + k], r[6 + k]];
  const rotate = (r, v) => [dot(r.slice(0, 3), v), dot(r.slice(3, 6), v), dot(r.slice(6, 9), v)];
  // Two unit vectors completing z to a right-handed basis.
  function basisOf(z) {
    const helper = Math.abs(z[2]) < 0.9 ? [0, 0, 1] : [1, 0, 0];
    const x = unit(cross(helper, z));
    return [x, cross(z, x), z];
  }
  function multiply(a, b) {
    const out = new Float32Array(16);
    for (let c = 0; c < 4; c++)
      for (let r = 0; r < 4; r++) {
        let s = 0;
        for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
        out[c * 4 + r] = s;
      }
    return out;
  }
  function perspective(fovy, aspect, near, far) {
    const f = 1 / Math.tan(fovy / 2);
    const m = new Float32Array(16);
    m[0] = f / aspect;
    m[5] = f;
    m[10] = (far + near) / (near - far);
    m[11] = -1;
    m[14] = (2 * far * near) / (near - far);
    return m;
  }
  function lookAt(eye, target, up) {
    const z = unit(sub(eye, target));
    const x = unit(cross(up, z));
    const y = cross(z, x);
    return new Float32Array([x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0, -dot(x, eye), -dot(y, eye), -dot(z, eye), 1]);
  }
  // The model matrix of axes (x, y, z) scaled by s, at t; and its normal matrix.
  function placement(axes, s, t) {
    const m = new Float32Array(16);
    const n = new Float32Array(9);
    for (let k = 0; k < 3; k++)
      for (let i = 0; i < 3; i++) {
        m[k * 4 + i] = axes[k][i] * s[k];
        n[k * 3 + i] = axes[k][i] / s[k];
      }
    m[12] = t[0];
    m[13] = t[1];
    m[14] = t[2];
    m[15] = 1;
    return { m, n };
  }

  // ---- the data per frame ----------------------------------------------------------------
  const vec3 = (array, i) => [array[i], array[i + 1], array[i + 2]];
  const poseAt = (array, f) => ({ p: vec3(array, 12 * f), r: array.slice(12 * f + 3, 12 * f + 12) });
  const chainAt = (f) => Array.from({ length: points }, (_, k) => vec3(data.chain, 3 * (points * f + k)));
  const effectorAt = (f) => chainAt(f)[points - 1];
  const [speedLow, speedHigh] = data.geometry.speed_bounds;
  const topSpeed = speedHigh || Math.max(...data.command, ...data.speed, 1);

  // ---- WebGL -----------------------------------------------------------------------------
  const canvas = document.getElementById("scene");
  const contextStart = performance.now();
  const gl = canvas.getContext("webgl", { antialias: true, preserveDrawingBuffer: true });
  const contextMs = performance.now() - contextStart;
  let program, meshes, lines;

  function compile(type, source) {
    const s = gl.createShader(type);
    gl.shaderSource(s, source);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
    return s;
  }
  function buffer(values) {
    const b = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, b);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(values), gl.STATIC_DRAW);
    return { buffer: b, count: values.length / 6 };
  }
  // Interleaved position and normal per vertex, triangles.
  function cylinderMesh(segments, coneTip) {
    const v = [];
    const ring = (i) => [Math.cos((2 * Math.PI * i) / segments), Math.sin((2 * Math.PI * i) / segments)];
    for (let i = 0; i < segments; i++) {
      const [a, b] = [ring(i), ring(i + 1)];
      const top = coneTip ? [[0, 0], [0, 0]] : [a, b];
      const slope = coneTip ? 1 : 0;
      const na = unit([a[0], a[1], slope]);
      const nb = unit([b[0], b[1], slope]);
      v.push(a[0], a[1], 0, ...na, b[0], b[1], 0, ...nb, top[1][0], top[1][1], 1, ...nb);
      v.push(a[0], a[1], 0, ...na, top[1][0], top[1][1], 1, ...nb, top[0][0], top[0][1], 1, ...na);
      v.push(0, 0, 0, 0, 0, -1, b[0], b[1], 0, 0, 0, -1, a[0], a[1], 0, 0, 0, -1);
      if (!coneTip) v.push(0, 0, 1, 0, 0, 1, a[0], a[1], 1, 0, 0, 1, b[0], b[1], 1, 0, 0, 1);
    }
    return buffer(v);
  }
  function sphereMesh(rings, segments) {
    const v = [];
    const at = (i, j) => {
      const th = (Math.PI * i) / rings;
      const ph = (2 * Math.PI * j) / segments;
      return [Math.sin(th) * Math.cos(ph), Math.sin(th) * Math.sin(ph), Math.cos(th)];
    };
    for (let i = 0; i < rings; i++)
      for (let j = 0; j < segments; j++) {
        const [a, b, c, d] = [at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
        v.push(...a, ...a, ...b, ...b, ...c, ...c, ...a, ...a, ...c, ...c, ...d, ...d);
      }
    return buffer(v);
  }
  function lineBuffer(pts) {
    const v = [];
    pts.forEach((p) => v.push(p[0], p[1], p[2], 0, 0, 1));
    return buffer(v);
  }
  // The shader's attribute and uniform locations, looked up once.
  let at;
  function setUpGl() {
    program = gl.createProgram();
    gl.attachShader(program, compile(gl.VERTEX_SHADER, "attribute vec3 a_pos; attribute vec3 a_normal; uniform mat4 u_mvp; uniform mat3 u_normal; varying vec3 v_n; void main() { gl_Position = u_mvp * vec4(a_pos, 1.0); v_n = u_normal * a_normal; }"));
    gl.attachShader(program, compile(gl.FRAGMENT_SHADER, "precision mediump float; uniform vec3 u_colour; uniform float u_lit; varying vec3 v_n; void main() { float d = max(dot(normalize(v_n), normalize(vec3(0.3, -0.5, 0.8))), 0.0); gl_FragColor = vec4(u_colour * mix(1.0, 0.55 + 0.45 * d, u_lit), 1.0); }"));
    gl.linkProgram(program);
    if (!gl.getProgramParameter(program, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(program));
    gl.useProgram(program);
    const uniform = (n) => gl.getUniformLocation(program, n);
    at = { pos: gl.getAttribLocation(program, "a_pos"), normal: gl.getAttribLocation(program, "a_normal"), mvp: uniform("u_mvp"), normalMatrix: uniform("u_normal"), colour: uniform("u_colour"), lit: uniform("u_lit") };
    meshes = { cylinder: cylinderMesh(24, false), cone: cylinderMesh(24, true), sphere: sphereMesh(12, 20) };
    const desiredPath = Array.from({ length: frames }, (_, f) => poseAt(data.desired, f).p);
    const trail = Array.from({ length: frames }, (_, f) => effectorAt(f));
    lines = { grid: lineBuffer(gridLines()), path: lineBuffer(desiredPath), trail: lineBuffer(trail) };
    gl.enable(gl.DEPTH_TEST);
  }

  // ---- the camera: orbit about a target, z up ----------------------------------------------
  const box = boundingBox();
  const home = { target: box.centre, distance: box.radius / Math.sin(Math.PI / 8), azimuth: -Math.PI / 2, elevation: Math.PI / 6 };
  const camera = Object.assign({}, home);
  // Following, the camera's target is the base at the shown frame plus what panning added, at
  // the robot's own scale (a long flight's box makes it small otherwise).
  const follow = { on: false, offset: [0, 0, 0] };
  const robotRadius = (() => {
    let r = reach;
    for (let f = 0; f < frames; f++) {
      const p = poseAt(data.base, f).p;
      chainAt(f).forEach((c) => (r = Math.max(r, norm(sub(c, p)))));
    }
    return 1.2 * r;
  })();
  function target() {
    return follow.on ? add(poseAt(data.base, state.frame).p, follow.offset) : camera.target;
  }
  function setFollow(on) {
    follow.on = on;
    follow.offset = [0, 0, 0];
    camera.distance = on ? robotRadius / Math.sin(Math.PI / 8) : home.distance;
    document.getElementById("follow").checked = on;
  }
  function boundingBox() {
    const lo = [Infinity, Infinity, Infinity];
    const hi = [-Infinity, -Infinity, -Infinity];
    const take = (p, r) => p.forEach((x, i) => ((lo[i] = Math.min(lo[i], x - r)), (hi[i] = Math.max(hi[i], x + r))));
    for (let f = 0; f < frames; f++) {
      take(poseAt(data.base, f).p, reach);
      chainAt(f).forEach((p) => take(p, 0));
    }
    data.obstacles.forEach((o) => take(o.center, o.radius));
    return { centre: scale(add(lo, hi), 0.5), radius: 0.5 * norm(sub(hi, lo)) * 1.05 };
  }
  function eye() {
    const c = Math.cos(camera.elevation);
    return add(target(), scale([c * Math.cos(camera.azimuth), c * Math.sin(camera.azimuth), Math.sin(camera.elevation)], camera.distance));
  }
  function viewProjection() {
    const aspect = canvas.width / Math.max(canvas.height, 1);
    const near = camera.distance / 100;
    return multiply(perspective(Math.PI / 4, aspect, near, camera.distance * 20), lookAt(eye(), target(), [0, 0, 1]));
  }
  function gridLines() {
    const step = Math.pow(10, Math.floor(Math.log10(Math.max(box.radius, 0.1)))) / 2;
    const span = Math.ceil((box.radius * 2) / step) * step;
    const [cx, cy] = [Math.round(box.centre[0] / step) * step, Math.round(box.centre[1] / step) * step];
    const out = [];
    for (let s = -span; s <= span + 1e-9; s += step) {
      out.push([cx + s, cy - span, 0], [cx + s, cy + span, 0], [cx - span, cy + s, 0], [cx + span, cy + s, 0]);
    }
    return out;
  }

  if (gl) setUpGl();
  else document.getElementById("no-webgl").hidden = false;

  // ---- drawing ------------------------------------------------------------------------------
  let vp = null;
  function draw(mesh, place, colour, lit, mode, count) {
    gl.bindBuffer(gl.ARRAY_BUFFER, mesh.buffer);
    gl.enableVertexAttribArray(at.pos);
    gl.vertexAttribPointer(at.pos, 3, gl.FLOAT, false, 24, 0);
    gl.enableVertexAttribArray(at.normal);
    gl.vertexAttribPointer(at.normal, 3, gl.FLOAT, false, 24, 12);
    gl.uniformMatrix4fv(at.mvp, false, multiply(vp, place.m));
    gl.uniformMatrix3fv(at.normalMatrix, false, place.n);
    gl.uniform3fv(at.colour, rgb(colour));
    gl.uniform1f(at.lit, lit);
    gl.drawArrays(mode === undefined ? gl.TRIANGLES : mode, 0, count === undefined ? mesh.count : count);
  }
  const identity = placement([[1, 0, 0], [0, 1, 0], [0, 0, 1]], [1, 1, 1], [0, 0, 0]);
  // A cylinder (or cone) of radius r from a to b.
  function segment(mesh, a, b, r, colour) {
    const d = sub(b, a);
    const length = norm(d);
    if (length < 1e-9) return;
    const axes = basisOf(scale(d, 1 / length));
    draw(mesh, placement(axes, [r, r, length], a), colour, 1);
  }
  function sphere(c, r, colour) {
    draw(meshes.sphere, placement([[1, 0, 0], [0, 1, 0], [0, 0, 1]], [r, r, r], c), colour, 1);
  }
  function triad(p, r, length, radius, colours) {
    [0, 1, 2].forEach((k) => segment(meshes.cylinder, p, add(p, scale(column(r, k), length)), radius, colours[k]));
  }
  function drawBase(f) {
    const { p, r } = poseAt(data.base, f);
    const z = column(r, 2);
    const h = 0.12 * reach;
    // The hub is centred on R's origin: the browser test looks for its colour there.
    draw(meshes.cylinder, placement([column(r, 0), column(r, 1), z], [0.28 * reach, 0.28 * reach, h], sub(p, scale(z, h / 2))), COLOURS.base, 1);
    data.geometry.rotors.forEach((rotor, k) => {
      const at = add(p, rotate(r, rotor.position));
      const axis = unit(rotate(r, rotor.axis));
      const clamped = data.clamped[nu * f + k] === 1;
      segment(meshes.cylinder, p, at, 0.03 * reach, COLOURS.base);
      const axes = basisOf(axis);
      draw(meshes.cylinder, placement(axes, [0.2 * reach, 0.2 * reach, 0.015 * reach], at), clamped ? COLOURS.clamped : COLOURS.disc, 1);
      // Thrust is k_f u: the arrow grows with u = speed^2, from a stub at zero.
      const u = Math.pow(data.command[nu * f + k] / topSpeed, 2);
      const length = reach * (0.08 + 0.37 * Math.min(u, 1));
      const colour = clamped ? COLOURS.clamped : COLOURS.thrust;
      const neck = add(at, scale(axis, 0.7 * length));
      segment(meshes.cylinder, at, neck, 0.025 * reach, colour);
      segment(meshes.cone, neck, add(at, scale(axis, length)), 0.06 * reach, colour);
    });
  }
  function drawArm(f) {
    const chain = chainAt(f);
    const radius = 0.035 * reach;
    for (let k = 0; k + 1 < points; k++) segment(meshes.cylinder, chain[k], chain[k + 1], radius, COLOURS.link);
    chain.slice(0, points - 1).forEach((p) => sphere(p, 1.3 * radius, COLOURS.joint));
    const ee = chain[points - 1];
    sphere(ee, 1.5 * radius, COLOURS.effector);
    triad(ee, data.ee.slice(9 * f, 9 * f + 9), 0.35 * reach, 0.35 * radius, [COLOURS.axisX, COLOURS.axisY, COLOURS.axisZ]);
    const desired = poseAt(data.desired, f);
    sphere(desired.p, 0.9 * radius, COLOURS.desired);
    triad(desired.p, desired.r, 0.5 * reach, 0.2 * radius, [COLOURS.desired, COLOURS.desired, COLOURS.desired]);
  }
  function render() {
    if (!gl) return;
    resize(canvas);
    gl.viewport(0, 0, canvas.width, canvas.height);
    gl.clearColor(1, 1, 1, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    vp = viewProjection();
    draw(lines.grid, identity, COLOURS.grid, 0, gl.LINES);
    draw(lines.path, identity, COLOURS.path, 0, gl.LINE_STRIP);
    draw(lines.trail, identity, COLOURS.trail, 0, gl.LINE_STRIP, state.frame + 1);
    data.obstacles.forEach((o) => sphere(o.center, Math.max(o.radius, 0.01), COLOURS.obstacle));
    drawBase(state.frame);
    drawArm(state.frame);
  }
  function resize(c) {
    const ratio = window.devicePixelRatio || 1;
    const [w, h] = [Math.round(c.clientWidth * ratio), Math.round(c.clientHeight * ratio)];
    if (c.width !== w || c.height !== h) [c.width, c.height] = [w, h];
  }

  // ---- traces -------------------------------------------------------------------------------
  const traceCanvases = ["trace-error", "trace-tilt", "trace-rotors"].map((id) => document.getElementById(id));
  const palette = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf", "#393b79", "#637939", "#8c6d31"];
  const traceSeries = [
    [{ values: data.error.map((e) => 1e3 * e), colour: "#333" }],
    [{ values: data.tilt.map((a) => (180 / Math.PI) * a), colour: "#333" }],
    Array.from({ length: nu }, (_, k) => ({ values: data.speed.filter((_, i) => i % nu === k), colour: palette[k % palette.length] })),
  ];
  const traceBounds = [[], [], [speedLow, speedHigh].filter((b) => b !== null)];
  const margin = { left: 44, right: 8, top: 18, bottom: 16 };
  function traceX(c, t) {
    const span = data.t[frames - 1] - data.t[0] || 1;
    return margin.left + ((t - data.t[0]) / span) * (c.width - margin.left - margin.right);
  }
  // Each trace is drawn once per size into an offscreen canvas; a frame copies it and adds
  // the cursor (thousands of segments per trace, every frame of playback otherwise).
  const traceCache = new Map();
  function plotTrace(c, series, bounds) {
    const plot = document.createElement("canvas");
    [plot.width, plot.height] = [c.width, c.height];
    const g = plot.getContext("2d");
    const ratio = window.devicePixelRatio || 1;
    const all = series.flatMap((s) => s.values).concat(bounds);
    let [lo, hi] = [Math.min(...all), Math.max(...all)];
    if (!(hi > lo)) [lo, hi] = [lo - 1, hi + 1];
    const y = (v) => c.height - margin.bottom - ((v - lo) / (hi - lo)) * (c.height - margin.top - margin.bottom);
    g.font = `${11 * ratio}px system-ui, sans-serif`;
    g.fillStyle = "#555";
    g.fillText(c.dataset.title, margin.left, 12 * ratio);
    g.fillText(hi.toPrecision(3), 2, y(hi) + 4);
    g.fillText(lo.toPrecision(3), 2, y(lo));
    g.setLineDash([4, 3]);
    g.strokeStyle = "#999";
    bounds.forEach((b) => {
      g.beginPath();
      g.moveTo(margin.left, y(b));
      g.lineTo(c.width - margin.right, y(b));
      g.stroke();
    });
    g.setLineDash([]);
    series.forEach((s) => {
      g.strokeStyle = s.colour;
      g.beginPath();
      s.values.forEach((v, f) => (f ? g.lineTo(traceX(c, data.t[f]), y(v)) : g.moveTo(traceX(c, data.t[f]), y(v))));
      g.stroke();
    });
    return plot;
  }
  function drawTrace(c, series, bounds) {
    resize(c);
    let plot = traceCache.get(c);
    if (!plot || plot.width !== c.width || plot.height !== c.height) {
      plot = plotTrace(c, series, bounds);
      traceCache.set(c, plot);
    }
    const g = c.getContext("2d");
    g.clearRect(0, 0, c.width, c.height);
    g.drawImage(plot, 0, 0);
    g.strokeStyle = "#c00";
    g.beginPath();
    g.moveTo(traceX(c, data.t[state.frame]), margin.top);
    g.lineTo(traceX(c, data.t[state.frame]), c.height - margin.bottom);
    g.stroke();
  }
  function drawTraces() {
    traceCanvases.forEach((c, k) => drawTrace(c, traceSeries[k], traceBounds[k]));
  }

  // ---- time, playback and input ---------------------------------------------------------------
  const state = { frame: 0, playing: false, speed: 1, clock: data.t[0], last: null };
  const slider = document.getElementById("slider");
  const play = document.getElementById("play");
  slider.max = String(frames - 1);
  // The last frame at or before t (the first for earlier t).
  function frameAt(t) {
    let [lo, hi] = [0, frames - 1];
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (data.t[mid] <= t + 1e-9) lo = mid;
      else hi = mid - 1;
    }
    return lo;
  }
  function show(frame) {
    state.frame = Math.max(0, Math.min(frames - 1, frame));
    slider.value = String(state.frame);
    document.getElementById("clock").textContent = `t = ${data.t[state.frame].toFixed(3)} s / ${data.t[frames - 1].toFixed(2)} s`;
    render();
    drawTraces();
  }
  function setPlaying(on) {
    state.playing = on;
    play.textContent = on ? "Pause" : "Play";
    state.last = null;
    if (on) {
      if (state.frame === frames - 1) show(0);
      state.clock = data.t[state.frame];
      requestAnimationFrame(tick);
    }
  }
  function tick(now) {
    if (!state.playing) return;
    if (state.last !== null) state.clock += ((now - state.last) / 1000) * state.speed;
    state.last = now;
    const f = frameAt(state.clock);
    if (f !== state.frame) show(f);
    if (state.frame === frames - 1) setPlaying(false);
    else requestAnimationFrame(tick);
  }
  slider.addEventListener("input", () => {
    state.clock = data.t[Number(slider.value)];
    show(Number(slider.value));
  });
  play.addEventListener("click", () => setPlaying(!state.playing));
  document.getElementById("speed").addEventListener("change", (e) => (state.speed = Number(e.target.value)));
  document.getElementById("reset").addEventListener("click", () => {
    Object.assign(camera, home);
    setFollow(follow.on);
    render();
  });
  document.getElementById("follow").addEventListener("change", (e) => {
    setFollow(e.target.checked);
    render();
  });
  traceCanvases.forEach((c) =>
    c.addEventListener("mousedown", (e) => {
      const x = (e.offsetX * c.width) / c.clientWidth;
      const span = c.width - margin.left - margin.right;
      const t = data.t[0] + ((x - margin.left) / span) * (data.t[frames - 1] - data.t[0]);
      state.clock = t;
      show(frameAt(t));
    }),
  );
  let drag = null;
  canvas.addEventListener("contextmenu", (e) => e.preventDefault());
  canvas.addEventListener("mousedown", (e) => (drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 }));
  window.addEventListener("mouseup", () => (drag = null));
  window.addEventListener("mousemove", (e) => {
    if (!drag) return;
    const [dx, dy] = [e.clientX - drag.x, e.clientY - drag.y];
    [drag.x, drag.y] = [e.clientX, e.clientY];
    if (drag.pan) {
      const forward = unit(sub(target(), eye()));
      const right = unit(cross(forward, [0, 0, 1]));
      const up = cross(right, forward);
      const k = camera.distance / canvas.clientHeight;
      const shift = add(scale(right, -dx * k), scale(up, dy * k));
      if (follow.on) follow.offset = add(follow.offset, shift);
      else camera.target = add(camera.target, shift);
    } else {
      camera.azimuth -= dx * 0.01;
      camera.elevation = Math.max(-1.5, Math.min(1.5, camera.elevation + dy * 0.01));
    }
    render();
  });
  canvas.addEventListener(
    "wheel",
    (e) => {
      e.preventDefault();
      camera.distance *= Math.exp(e.deltaY * 0.001);
      render();
    },
    { passive: false },
  );
  window.addEventListener("resize", () => show(state.frame));

  // ---- metadata, the test hook, first frame ------------------------------------------------------
  const meta = data.meta;
  const facts = [
    ["model", `${meta.model} (spec ${meta.spec_hash})`],
    ["seed", meta.seed],
    ["k", String(meta.k)],
    ["sensing", meta.imu ? "IMU suite and navigation filter" : "motion capture"],
    ["duration", `${meta.duration_s.toFixed(3)} s`],
    ["stopped", meta.stop || "no: flew to the end"],
    ["frames", `${frames} of ${meta.samples} samples (every ${meta.stride}${meta.finite_samples < meta.samples ? `; the state is not finite after sample ${meta.finite_samples}` : ""})`],
    ["from", meta.source],
  ];
  const dl = document.getElementById("meta");
  facts.forEach(([k, v]) => {
    const div = document.createElement("div");
    const [dt, dd] = [document.createElement("dt"), document.createElement("dd")];
    [dt.textContent, dd.textContent] = [k, v];
    div.append(dt, dd);
    dl.append(div);
  });

  // For tests and scripts: the frame at a time, the camera, the colours.
  window.skyarm = {
    setTime(t) {
      setPlaying(false);
      state.clock = t;
      show(frameAt(t));
      return data.t[state.frame];
    },
    time: () => data.t[state.frame],
    viewProjection: () => Array.from(viewProjection()),
    colours: COLOURS,
    errors,
  };
  function probe(loadMs) {
    const rect = canvas.getBoundingClientRect();
    const info = {
      load_ms: loadMs,
      context_ms: contextMs,
      webgl: !!gl,
      frames,
      stride: meta.stride,
      time: data.t[state.frame],
      view_projection: Array.from(viewProjection()),
      eye: eye(),
      canvas: { left: rect.left, top: rect.top, width: canvas.width, height: canvas.height, pixel_ratio: window.devicePixelRatio || 1 },
      colours: COLOURS,
      gl_error: gl ? gl.getError() : 0,
      errors,
    };
    document.getElementById("skyarm-probe").textContent = JSON.stringify(info);
  }
  try {
    // `#t=T` opens the page paused at T; `size=WxH` lays it out at W x H CSS pixels whatever
    // the window (a figure of a chosen size; the browser test's probe and screenshot agree);
    // `follow=1` starts with the camera following the base.
    const hash = new URLSearchParams(location.hash.slice(1));
    const size = /^(\d+)x(\d+)$/.exec(hash.get("size") || "");
    if (size) Object.assign(document.body.style, { width: `${size[1]}px`, height: `${size[2]}px`, flex: "none" });
    if (hash.get("follow") === "1") setFollow(true);
    if (hash.has("t")) window.skyarm.setTime(Number(hash.get("t")));
    else show(0);
  } catch (e) {
    errors.push(String(e && e.message ? e.message : e));
  }
  probe(performance.now());
})();
