// The report's 3-D map: every occupied voxel one instance of a cube, drawn by WebGL2 in one call.
// Data come from the <script id="map-data" type="application/json"> element: voxel edge (m), centres
// (base64 little-endian float32, x y z per voxel), colours (base64 uint8, r g b per voxel) and the
// map's bounds (m, or null). A floor grid of 1 m squares and the x, y, z axes (red, green, blue, 1 m
// long, labelled) give the scale. Drag to orbit, wheel to zoom, double-click to reset.
// window.entromapViewer reports what was drawn.
(function () {
  "use strict";
  const data = JSON.parse(document.getElementById("map-data").textContent);
  const canvas = document.getElementById("map-canvas");
  const status = document.getElementById("map-status");
  const bytes = (b64) => Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
  const centres = new Float32Array(bytes(data.centres).buffer);
  const colors = bytes(data.colors);
  const n = centres.length / 3;
  window.entromapViewer = { instances: n, frames: 0 };
  const gl = canvas.getContext("webgl2", { antialias: true, preserveDrawingBuffer: true });
  if (!gl) {
    status.textContent = "This browser has no WebGL2: the 3-D view cannot be shown.";
    return;
  }

  function shader(type, src) {
    const s = gl.createShader(type);
    gl.shaderSource(s, src);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
    return s;
  }
  // both programs colour a fragment by the colour their vertex shader passes on
  const FLAT = `#version 300 es
    precision mediump float;
    in vec3 v_color;
    out vec4 colour;
    void main() { colour = vec4(v_color, 1.0); }`;
  function program(vertexSource) {
    const p = gl.createProgram();
    gl.attachShader(p, shader(gl.VERTEX_SHADER, vertexSource));
    gl.attachShader(p, shader(gl.FRAGMENT_SHADER, FLAT));
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
    return p;
  }
  const prog = program(`#version 300 es
    layout(location = 0) in vec3 a_pos;
    layout(location = 1) in vec3 a_normal;
    layout(location = 2) in vec3 a_offset;
    layout(location = 3) in vec3 a_color;
    uniform mat4 u_view_proj;
    uniform float u_size;
    out vec3 v_color;
    void main() {
      gl_Position = u_view_proj * vec4(a_offset + a_pos * u_size, 1.0);
      float light = 0.55 + 0.45 * max(dot(a_normal, normalize(vec3(0.4, 0.3, 0.85))), 0.0);
      v_color = a_color * light;
    }`);

  // a unit cube centred on the origin: 6 faces x 2 triangles, position and normal per vertex
  const cube = [];
  const faces = [[0, 1], [0, -1], [1, 1], [1, -1], [2, 1], [2, -1]];
  for (const [axis, sign] of faces) {
    const u = (axis + 1) % 3, v = (axis + 2) % 3;
    const corner = (a, b) => {
      const p = [0, 0, 0];
      p[axis] = 0.5 * sign; p[u] = a; p[v] = b;
      const nrm = [0, 0, 0];
      nrm[axis] = sign;
      return p.concat(nrm);
    };
    const quad = sign > 0 ? [[-.5, -.5], [.5, -.5], [.5, .5], [-.5, -.5], [.5, .5], [-.5, .5]]
                          : [[-.5, -.5], [.5, .5], [.5, -.5], [-.5, -.5], [-.5, .5], [.5, .5]];
    for (const [a, b] of quad) cube.push(...corner(a, b));
  }
  const vao = gl.createVertexArray();
  gl.bindVertexArray(vao);
  function buffer(array, loc, size, type, normalized, stride, offset, divisor) {
    gl.bindBuffer(gl.ARRAY_BUFFER, gl.createBuffer());
    gl.bufferData(gl.ARRAY_BUFFER, array, gl.STATIC_DRAW);
    for (let k = 0; k < loc.length; k++) {
      gl.enableVertexAttribArray(loc[k]);
      gl.vertexAttribPointer(loc[k], size, type, normalized, stride, offset[k]);
      gl.vertexAttribDivisor(loc[k], divisor);
    }
  }
  buffer(new Float32Array(cube), [0, 1], 3, gl.FLOAT, false, 24, [0, 12], 0);
  buffer(centres, [2], 3, gl.FLOAT, false, 12, [0], 1);
  buffer(colors, [3], 3, gl.UNSIGNED_BYTE, true, 3, [0], 1);

  // the extent shown: the map's bounds, else the voxels' bounding box
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  if (data.bounds) {
    for (let k = 0; k < 3; k++) { lo[k] = data.bounds[0][k]; hi[k] = data.bounds[1][k]; }
  } else {
    for (let i = 0; i < n; i++) for (let k = 0; k < 3; k++) {
      lo[k] = Math.min(lo[k], centres[3 * i + k]); hi[k] = Math.max(hi[k], centres[3 * i + k]);
    }
    if (!n) { lo.fill(0); hi.fill(1); }
  }
  const target = lo.map((l, k) => 0.5 * (l + hi[k]));
  const radius = Math.max(Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]), 1.0);

  // the floor grid (1 m squares over the extent, at its floor) and the axes from the floor's corner
  const lineProg = program(`#version 300 es
    layout(location = 0) in vec3 a_pos;
    layout(location = 1) in vec3 a_color;
    uniform mat4 u_view_proj;
    out vec3 v_color;
    void main() { gl_Position = u_view_proj * vec4(a_pos, 1.0); v_color = a_color; }`);
  const lines = [];
  const segment = (a, b, c) => lines.push(...a, ...c, ...b, ...c);
  const grey = [0.72, 0.72, 0.70], floor = lo[2];
  const x0 = Math.floor(lo[0]), x1 = Math.ceil(hi[0]), y0 = Math.floor(lo[1]), y1 = Math.ceil(hi[1]);
  for (let x = x0; x <= x1; x++) segment([x, y0, floor], [x, y1, floor], grey);
  for (let y = y0; y <= y1; y++) segment([x0, y, floor], [x1, y, floor], grey);
  const lift = 0.01 * radius;                // the axes just over the grid lines they run along
  const origin = [x0, y0, floor + lift];
  const axisEnds = [[x0 + 1, y0, floor + lift], [x0, y0 + 1, floor + lift], [x0, y0, floor + lift + 1]];
  const axisColours = [[0.85, 0.1, 0.1], [0.1, 0.6, 0.1], [0.1, 0.25, 0.9]];
  for (let k = 0; k < 3; k++) segment(origin, axisEnds[k], axisColours[k]);
  const lineVao = gl.createVertexArray();
  gl.bindVertexArray(lineVao);
  buffer(new Float32Array(lines), [0, 1], 3, gl.FLOAT, false, 24, [0, 12], 0);
  const lineCount = lines.length / 6;
  const labels = ["x", "y", "z"].map((name, k) => {
    const el = document.createElement("span");
    el.className = "axis-label";
    el.textContent = name + " (1 m)";
    el.style.color = "rgb(" + axisColours[k].map((c) => Math.round(255 * c)).join(",") + ")";
    canvas.parentElement.appendChild(el);     // the canvas's wrapper, positioned: labels sit over it
    return el;
  });
  window.entromapViewer.gridLines = lineCount / 2 - 3;
  const home = { yaw: -2.2, pitch: 0.7, dist: 1.4 * radius };
  const cam = Object.assign({}, home);

  function perspective(fovy, aspect, near, far) {
    const f = 1 / Math.tan(fovy / 2), d = near - far;
    return [f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) / d, -1, 0, 0, 2 * far * near / d, 0];
  }
  function lookAt(eye, at) {
    const sub = (a, b) => a.map((x, k) => x - b[k]);
    const norm = (a) => { const l = Math.hypot(...a); return a.map((x) => x / l); };
    const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const z = norm(sub(eye, at)), x = norm(cross([0, 0, 1], z)), y = cross(z, x);
    return [x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0, -dot(x, eye), -dot(y, eye), -dot(z, eye), 1];
  }
  function multiply(a, b) {          // column-major 4x4: a * b
    const out = new Array(16).fill(0);
    for (let c = 0; c < 4; c++) for (let r = 0; r < 4; r++) for (let k = 0; k < 4; k++) out[4 * c + r] += a[4 * k + r] * b[4 * c + k];
    return out;
  }

  const uViewProj = gl.getUniformLocation(prog, "u_view_proj");
  const uSize = gl.getUniformLocation(prog, "u_size");
  const uLineViewProj = gl.getUniformLocation(lineProg, "u_view_proj");
  let pending = false;
  function draw() {
    pending = false;
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(canvas.clientWidth * dpr)), h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    gl.viewport(0, 0, w, h);
    gl.clearColor(0.97, 0.97, 0.96, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.enable(gl.CULL_FACE);
    const eye = [target[0] + cam.dist * Math.cos(cam.pitch) * Math.cos(cam.yaw),
                 target[1] + cam.dist * Math.cos(cam.pitch) * Math.sin(cam.yaw),
                 target[2] + cam.dist * Math.sin(cam.pitch)];
    const viewProj = new Float32Array(
      multiply(perspective(0.8, w / h, radius / 500, radius * 20), lookAt(eye, target)));
    gl.useProgram(lineProg);
    gl.uniformMatrix4fv(uLineViewProj, false, viewProj);
    gl.bindVertexArray(lineVao);
    gl.drawArrays(gl.LINES, 0, lineCount);
    gl.useProgram(prog);
    gl.uniformMatrix4fv(uViewProj, false, viewProj);
    gl.uniform1f(uSize, data.voxel_size * 0.95);
    gl.bindVertexArray(vao);
    gl.drawArraysInstanced(gl.TRIANGLES, 0, 36, n);
    for (let k = 0; k < 3; k++) {          // each axis label at its axis's end, on the page
      const p = axisEnds[k], m = viewProj;
      const cx = m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + m[12], cy = m[1] * p[0] + m[5] * p[1] + m[9] * p[2] + m[13];
      const cw = m[3] * p[0] + m[7] * p[1] + m[11] * p[2] + m[15];
      const visible = cw > 0;
      labels[k].style.display = visible ? "" : "none";
      labels[k].style.left = ((0.5 + 0.5 * cx / cw) * canvas.clientWidth) + "px";
      labels[k].style.top = ((0.5 - 0.5 * cy / cw) * canvas.clientHeight) + "px";
    }
    window.entromapViewer.frames += 1;
  }
  function redraw() { if (!pending) { pending = true; requestAnimationFrame(draw); } }

  let drag = null;
  canvas.addEventListener("pointerdown", (e) => { drag = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); });
  canvas.addEventListener("pointerup", () => { drag = null; });
  canvas.addEventListener("pointermove", (e) => {
    if (!drag) return;
    cam.yaw -= 0.01 * (e.clientX - drag[0]);
    cam.pitch = Math.max(-1.5, Math.min(1.5, cam.pitch + 0.01 * (e.clientY - drag[1])));
    drag = [e.clientX, e.clientY];
    redraw();
  });
  canvas.addEventListener("wheel", (e) => { e.preventDefault(); cam.dist *= Math.exp(0.001 * e.deltaY); redraw(); },
                          { passive: false });
  canvas.addEventListener("dblclick", () => { Object.assign(cam, home); redraw(); });
  window.addEventListener("resize", redraw);
  status.textContent = n + " occupied voxels, " + data.voxel_size + " m cubes, on a floor grid of 1 m squares; " +
    "drag to orbit, wheel to zoom, double-click to reset";
  draw();
})();
