// The report's 3-D map: every occupied voxel one instance of a cube, drawn by WebGL2 in one call.
// Data come from the <script id="map-data" type="application/json"> element: voxel edge (m), centres
// (base64 little-endian float32, x y z per voxel) and colours (base64 uint8, r g b per voxel).
// Drag to orbit, wheel to zoom, double-click to reset. window.entromapViewer reports what was drawn.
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
  const prog = gl.createProgram();
  gl.attachShader(prog, shader(gl.VERTEX_SHADER, `#version 300 es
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
    }`));
  gl.attachShader(prog, shader(gl.FRAGMENT_SHADER, `#version 300 es
    precision mediump float;
    in vec3 v_color;
    out vec4 colour;
    void main() { colour = vec4(v_color, 1.0); }`));
  gl.linkProgram(prog);
  if (!gl.getProgramParameter(prog, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(prog));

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

  // orbit camera around the centre of the voxels' bounding box, z up
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < n; i++) for (let k = 0; k < 3; k++) {
    lo[k] = Math.min(lo[k], centres[3 * i + k]); hi[k] = Math.max(hi[k], centres[3 * i + k]);
  }
  const target = n ? lo.map((l, k) => 0.5 * (l + hi[k])) : [0, 0, 0];
  const radius = n ? Math.max(Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]), 1.0) : 1.0;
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
    gl.useProgram(prog);
    gl.uniformMatrix4fv(uViewProj, false, new Float32Array(
      multiply(perspective(0.8, w / h, radius / 500, radius * 20), lookAt(eye, target))));
    gl.uniform1f(uSize, data.voxel_size * 0.95);
    gl.bindVertexArray(vao);
    gl.drawArraysInstanced(gl.TRIANGLES, 0, 36, n);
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
  status.textContent = n + " occupied voxels of " + data.voxel_size + " m; drag to orbit, wheel to zoom, double-click to reset";
  draw();
})();
