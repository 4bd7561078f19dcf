// nopath report: the 3-D scene and the C-space boundary of one answer, drawn with plain WebGL.
// Self-contained: reads its data from the page (<script id="nopath-data">), loads nothing.
(function () {
  "use strict";
  const D = JSON.parse(document.getElementById("nopath-data").textContent);

  function decode(s, Type) {
    const bin = atob(s);
    const u = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) u[i] = bin.charCodeAt(i);
    return new Type(u.buffer);
  }

  // ------------------------------------------------------------------ small matrix helpers
  function perspective(fovy, aspect, near, far) {
    const f = 1 / Math.tan(fovy / 2), nf = 1 / (near - far);
    return [f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * nf, -1, 0, 0, 2 * far * near * nf, 0];
  }
  function lookAt(e, c, up) {
    let z = [e[0] - c[0], e[1] - c[1], e[2] - c[2]];
    let n = Math.hypot(z[0], z[1], z[2]) || 1;
    z = z.map((v) => v / n);
    let x = [up[1] * z[2] - up[2] * z[1], up[2] * z[0] - up[0] * z[2], up[0] * z[1] - up[1] * z[0]];
    n = Math.hypot(x[0], x[1], x[2]) || 1;
    x = x.map((v) => v / n);
    const y = [z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]];
    const d = (a) => -(a[0] * e[0] + a[1] * e[1] + a[2] * e[2]);
    return [x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0, d(x), d(y), d(z), 1];
  }
  function mul(a, b) {
    const o = new Array(16).fill(0);
    for (let i = 0; i < 4; i++)
      for (let j = 0; j < 4; j++)
        for (let k = 0; k < 4; k++) o[j * 4 + i] += a[k * 4 + i] * b[j * 4 + k];
    return o;
  }
  const IDENTITY = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
  function poseMatrix(P, off) {
    // a (3, 4) row-major pose at P[off..off+12] -> column-major mat4
    return [P[off], P[off + 4], P[off + 8], 0, P[off + 1], P[off + 5], P[off + 9], 0,
      P[off + 2], P[off + 6], P[off + 10], 0, P[off + 3], P[off + 7], P[off + 11], 1];
  }

  // ------------------------------------------------------------------------- the renderer
  const VS = "attribute vec3 p; attribute vec3 n; uniform mat4 mvp; uniform mat4 model;" +
    "varying vec3 vn; void main(){ vn = mat3(model) * n; gl_Position = mvp * vec4(p, 1.0); }";
  const FS = "precision mediump float; varying vec3 vn; uniform vec4 color; uniform float lit;" +
    "void main(){ vec3 L = normalize(vec3(0.35, -0.45, 0.82)); float len = length(vn);" +
    "float k = len > 0.0 ? 0.45 + 0.55 * abs(dot(vn / len, L)) : 1.0;" +
    "gl_FragColor = vec4(color.rgb * mix(1.0, k, lit), color.a); }";
  const PVS = "attribute vec3 p; attribute vec3 c; uniform mat4 mvp; uniform float size;" +
    "varying vec3 vc; void main(){ vc = c; gl_Position = mvp * vec4(p, 1.0); gl_PointSize = size; }";
  const PFS = "precision mediump float; varying vec3 vc; void main(){ gl_FragColor = vec4(vc, 1.0); }";

  function compile(gl, vs, fs) {
    const prog = gl.createProgram();
    for (const [type, src] of [[gl.VERTEX_SHADER, vs], [gl.FRAGMENT_SHADER, fs]]) {
      const s = gl.createShader(type);
      gl.shaderSource(s, src);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
      gl.attachShader(prog, s);
    }
    gl.linkProgram(prog);
    return prog;
  }

  class Viewer {
    constructor(canvas, centre, radius) {
      this.canvas = canvas;
      const gl = canvas.getContext("webgl", { antialias: true, preserveDrawingBuffer: true });
      if (!gl) throw new Error("this browser has no WebGL");
      this.gl = gl;
      this.mesh = compile(gl, VS, FS);
      this.pts = compile(gl, PVS, PFS);
      this.items = []; // {buf, count, model, color, visible, id, mode}
      this.centre = centre;
      this.az = -0.9; this.el = 0.45; this.dist = radius * 2.4;
      this.pickFb = null;
      gl.enable(gl.DEPTH_TEST);
      this._mouse(canvas);
      this.pending = false;
    }
    _mouse(canvas) {
      let drag = null;
      canvas.addEventListener("mousedown", (e) => { drag = [e.clientX, e.clientY]; });
      window.addEventListener("mouseup", () => { drag = null; });
      window.addEventListener("mousemove", (e) => {
        if (!drag) return;
        this.az -= (e.clientX - drag[0]) * 0.01;
        this.el = Math.max(-1.5, Math.min(1.5, this.el + (e.clientY - drag[1]) * 0.01));
        drag = [e.clientX, e.clientY];
        this.draw();
      });
      canvas.addEventListener("wheel", (e) => {
        e.preventDefault();
        this.dist *= Math.exp(e.deltaY * 0.001);
        this.draw();
      }, { passive: false });
    }
    addMesh(V, T, color, id) {
      // flat normals: one vertex per triangle corner
      const gl = this.gl, m = T.length / 3, data = new Float32Array(m * 18);
      for (let f = 0; f < m; f++) {
        const a = T[3 * f] * 3, b = T[3 * f + 1] * 3, c = T[3 * f + 2] * 3;
        const ux = V[b] - V[a], uy = V[b + 1] - V[a + 1], uz = V[b + 2] - V[a + 2];
        const vx = V[c] - V[a], vy = V[c + 1] - V[a + 1], vz = V[c + 2] - V[a + 2];
        const nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
        [a, b, c].forEach((k, i) => {
          data.set([V[k], V[k + 1], V[k + 2], nx, ny, nz], f * 18 + i * 6);
        });
      }
      const buf = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, buf);
      gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
      const item = { buf, count: m * 3, model: IDENTITY, color, visible: true, id, kind: "mesh" };
      this.items.push(item);
      return item;
    }
    addPoints(P, C, size, mode) {
      // P (n*3) positions, C (n*3) colours; mode gl.POINTS or gl.LINES / gl.LINE_STRIP
      const gl = this.gl, n = P.length / 3, data = new Float32Array(n * 6);
      for (let i = 0; i < n; i++) data.set([P[3 * i], P[3 * i + 1], P[3 * i + 2], C[3 * i], C[3 * i + 1], C[3 * i + 2]], 6 * i);
      const buf = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, buf);
      gl.bufferData(gl.ARRAY_BUFFER, data, gl.DYNAMIC_DRAW);
      const item = { buf, count: n, visible: true, kind: "points", size, mode: mode === undefined ? gl.POINTS : mode };
      this.items.push(item);
      return item;
    }
    setPoints(item, P, C) {
      const gl = this.gl, n = P.length / 3, data = new Float32Array(n * 6);
      for (let i = 0; i < n; i++) data.set([P[3 * i], P[3 * i + 1], P[3 * i + 2], C[3 * i], C[3 * i + 1], C[3 * i + 2]], 6 * i);
      gl.bindBuffer(gl.ARRAY_BUFFER, item.buf);
      gl.bufferData(gl.ARRAY_BUFFER, data, gl.DYNAMIC_DRAW);
      item.count = n;
    }
    _matrices() {
      const w = this.canvas.clientWidth, h = this.canvas.clientHeight;
      if (this.canvas.width !== w || this.canvas.height !== h) { this.canvas.width = w; this.canvas.height = h; }
      const c = this.centre, ce = Math.cos(this.el);
      const eye = [c[0] + this.dist * ce * Math.cos(this.az), c[1] + this.dist * ce * Math.sin(this.az), c[2] + this.dist * Math.sin(this.el)];
      const proj = perspective(0.7, w / Math.max(h, 1), this.dist / 100, this.dist * 100);
      return mul(proj, lookAt(eye, c, [0, 0, 1]));
    }
    _drawMesh(it, vp, color, lit) {
      const gl = this.gl, prog = this.mesh;
      gl.bindBuffer(gl.ARRAY_BUFFER, it.buf);
      const p = gl.getAttribLocation(prog, "p"), n = gl.getAttribLocation(prog, "n");
      gl.enableVertexAttribArray(p); gl.enableVertexAttribArray(n);
      gl.vertexAttribPointer(p, 3, gl.FLOAT, false, 24, 0);
      gl.vertexAttribPointer(n, 3, gl.FLOAT, false, 24, 12);
      gl.uniformMatrix4fv(gl.getUniformLocation(prog, "mvp"), false, mul(vp, it.model));
      gl.uniformMatrix4fv(gl.getUniformLocation(prog, "model"), false, it.model);
      gl.uniform4fv(gl.getUniformLocation(prog, "color"), color);
      gl.uniform1f(gl.getUniformLocation(prog, "lit"), lit);
      gl.drawArrays(gl.TRIANGLES, 0, it.count);
    }
    draw() {
      if (this.pending) return;
      this.pending = true;
      requestAnimationFrame(() => { this.pending = false; this.drawNow(); });
    }
    drawNow() {
      const gl = this.gl, vp = this._matrices();
      gl.viewport(0, 0, this.canvas.width, this.canvas.height);
      gl.clearColor(0.97, 0.97, 0.98, 1);
      gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
      gl.useProgram(this.pts);
      for (const it of this.items) {
        if (it.kind !== "points" || !it.visible || !it.count) continue;
        gl.bindBuffer(gl.ARRAY_BUFFER, it.buf);
        const p = gl.getAttribLocation(this.pts, "p"), c = gl.getAttribLocation(this.pts, "c");
        gl.enableVertexAttribArray(p); gl.enableVertexAttribArray(c);
        gl.vertexAttribPointer(p, 3, gl.FLOAT, false, 24, 0);
        gl.vertexAttribPointer(c, 3, gl.FLOAT, false, 24, 12);
        gl.uniformMatrix4fv(gl.getUniformLocation(this.pts, "mvp"), false, vp);
        gl.uniform1f(gl.getUniformLocation(this.pts, "size"), it.size);
        gl.drawArrays(it.mode, 0, it.count);
      }
      gl.useProgram(this.mesh);
      const meshes = this.items.filter((it) => it.kind === "mesh" && it.visible);
      gl.disable(gl.BLEND); gl.depthMask(true);
      for (const it of meshes) if (it.color[3] >= 0.999) this._drawMesh(it, vp, it.color, 1);
      gl.enable(gl.BLEND); gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA); gl.depthMask(false);
      for (const it of meshes) if (it.color[3] < 0.999) this._drawMesh(it, vp, it.color, 1);
      gl.depthMask(true); gl.disable(gl.BLEND);
    }
    pick(x, y) {
      // the id of the mesh under canvas pixel (x, y), or -1: draw ids into an offscreen buffer
      const gl = this.gl, w = this.canvas.width, h = this.canvas.height;
      if (!this.pickFb || this.pickFb.w !== w || this.pickFb.h !== h) {
        const fb = gl.createFramebuffer(), tex = gl.createTexture(), rb = gl.createRenderbuffer();
        gl.bindTexture(gl.TEXTURE_2D, tex);
        gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, w, h, 0, gl.RGBA, gl.UNSIGNED_BYTE, null);
        gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
        gl.bindRenderbuffer(gl.RENDERBUFFER, rb);
        gl.renderbufferStorage(gl.RENDERBUFFER, gl.DEPTH_COMPONENT16, w, h);
        gl.bindFramebuffer(gl.FRAMEBUFFER, fb);
        gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, tex, 0);
        gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.RENDERBUFFER, rb);
        this.pickFb = { fb, w, h };
      }
      const vp = this._matrices();
      gl.bindFramebuffer(gl.FRAMEBUFFER, this.pickFb.fb);
      gl.viewport(0, 0, w, h);
      gl.clearColor(0, 0, 0, 0);
      gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
      gl.useProgram(this.mesh);
      gl.disable(gl.BLEND);
      for (const it of this.items) {
        if (it.kind !== "mesh" || !it.visible || it.id === undefined || it.id < 0) continue;
        const k = it.id + 1;
        this._drawMesh(it, vp, [(k & 255) / 255, ((k >> 8) & 255) / 255, 0, 1], 0);
      }
      const px = new Uint8Array(4);
      gl.readPixels(x, h - 1 - y, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      return px[3] ? px[0] + (px[1] << 8) - 1 : -1;
    }
  }

  // -------------------------------------------------------------------------- the scene
  const COLORS = D.colors;
  const lo = D.bounds[0], hi = D.bounds[1];
  const centre = [0, 1, 2].map((i) => (lo[i] + hi[i]) / 2);
  const radius = Math.max(0.3, 0.5 * Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]));
  const scene = new Viewer(document.getElementById("scene"), centre, radius);
  const P = D.robot.length;
  const names = [];
  const obstacleItems = D.obstacles.map((o, i) => {
    const rgb = o.role === "culprit" ? COLORS.culprit : o.role === "changed" ? COLORS.changed : COLORS.obstacle;
    const alpha = o.role === "culprit" ? 0.8 : o.role === "changed" ? 0.6 : 0.55;
    names.push(o.name + (o.role === "culprit" ? " (culprit)" : "") + " · " + o.kind);
    return scene.addMesh(decode(o.v, Float32Array), decode(o.t, Uint32Array), rgb.concat([alpha]), i);
  });
  const robotBase = D.obstacles.length;
  const robotMeshes = D.robot.map((r) => [decode(r.v, Float32Array), decode(r.t, Uint32Array)]);
  const goalItems = robotMeshes.map(([V, T], i) => {
    names.push("robot at goal: " + D.robot[i].name);
    return scene.addMesh(V, T, COLORS.robot.concat([D.ghost]), robotBase + i);
  });
  const robotItems = robotMeshes.map(([V, T], i) => {
    names.push("robot: " + D.robot[i].name);
    return scene.addMesh(V, T, COLORS.robot.concat([1]), robotBase + P + i);
  });
  const goalPoses = decode(D.goal_poses, Float32Array);
  goalItems.forEach((it, i) => { it.model = poseMatrix(goalPoses, 12 * i); });
  const motions = D.motions.map((m) => ({
    label: m.label, frames: m.frames, poses: decode(m.poses, Float32Array),
    configs: decode(m.configs, Float32Array), collides: m.collides,
  }));

  // ------------------------------------------------------------------------- C-space view
  let cspace = null;
  const B = D.boundary;
  const dof = D.joints.length;
  const cs = { joints: B ? B.joints.slice() : [0, Math.min(1, dof - 1), Math.min(2, dof - 1)] };
  function toCube(q, j) {
    // joint value -> [-1, 1] along the joint-limit box
    const l = D.lower[j], u = D.upper[j];
    return u > l ? (2 * (q - l)) / (u - l) - 1 : 0;
  }
  if (B) {
    const q = decode(B.q, Uint16Array), ob = decode(B.obstacle, Int16Array), sep = decode(B.sep, Uint8Array);
    cs.n = B.n;
    cs.value = (i, j) => B.lo[j] + (q[i * dof + j] / 65535) * (B.hi[j] - B.lo[j]);
    cs.color = new Float32Array(3 * B.n);
    for (let i = 0; i < B.n; i++) {
      const c = sep[i] ? D.palette[(ob[i] < 0 ? 0 : ob[i]) % D.palette.length] : COLORS.other;
      cs.color.set(c, 3 * i);
    }
    cspace = new Viewer(document.getElementById("cspace"), [0, 0, 0], 1.2);
    cspace.az = -0.7; cspace.el = 0.5; cspace.dist = 4.2;
    cs.cloud = cspace.addPoints(new Float32Array(0), new Float32Array(0), 2);
    const box = [];
    const edges = [[0, 1], [2, 3], [4, 5], [6, 7], [0, 2], [1, 3], [4, 6], [5, 7], [0, 4], [1, 5], [2, 6], [3, 7]];
    const corner = (k) => [(k & 1) ? 1 : -1, (k & 2) ? 1 : -1, (k & 4) ? 1 : -1];
    for (const [a, b] of edges) box.push(...corner(a), ...corner(b));
    cspace.addPoints(new Float32Array(box), new Float32Array(box.length).fill(0.55), 1, cspace.gl.LINES);
    cs.segment = cspace.addPoints(new Float32Array(6), new Float32Array(6), 1, cspace.gl.LINES);
    cs.path = cspace.addPoints(new Float32Array(0), new Float32Array(0), 1, cspace.gl.LINE_STRIP);
    cs.marks = cspace.addPoints(new Float32Array(9), new Float32Array(9), 11);
  }
  function cube3(q) { return cs.joints.map((j) => toCube(q[j], j)); }
  function updateCloud() {
    if (!cspace) return;
    const J = cs.joints, pos = new Float32Array(3 * cs.n);
    for (let i = 0; i < cs.n; i++) for (let k = 0; k < 3; k++) pos[3 * i + k] = toCube(cs.value(i, J[k]), J[k]);
    cspace.setPoints(cs.cloud, pos, cs.color);
    cspace.setPoints(cs.segment, new Float32Array(cube3(D.start).concat(cube3(D.goal))), new Float32Array([0, 0, 0, 0, 0, 0]));
    document.querySelectorAll(".axis-label").forEach((el, k) => { el.textContent = "axis " + "xyz"[k] + ": q" + J[k] + " " + D.joints[J[k]]; });
  }

  // -------------------------------------------------------------------------- state
  const state = { frame: 0, motion: 0, removal: -1, playing: null };
  const slider = document.getElementById("timeline");
  const frameLabel = document.getElementById("frame-label");
  const motionLabel = document.getElementById("motion-label");

  function hiddenNames() {
    return state.removal < 0 ? [] : D.removals[state.removal].removed;
  }
  function shownNames() {
    return state.removal < 0 ? [] : D.removals[state.removal].shown;
  }
  function render() {
    const m = motions[state.motion];
    const k = Math.min(state.frame, m.frames - 1);
    robotItems.forEach((it, i) => { it.model = poseMatrix(m.poses, (k * P + i) * 12); });
    const hide = new Set(hiddenNames());
    const shown = new Set(shownNames());
    D.obstacles.forEach((o, i) => {
      obstacleItems[i].visible = o.role === "changed" ? shown.has(o.name) : !hide.has(o.name);
    });
    slider.max = String(m.frames - 1);
    slider.value = String(k);
    const q = Array.from(m.configs.slice(k * dof, (k + 1) * dof));
    frameLabel.textContent = "frame " + (k + 1) + " of " + m.frames + " · q = [" + q.map((v) => v.toFixed(3)).join(", ") + "]";
    motionLabel.textContent = m.label;
    motionLabel.className = m.collides ? "collides" : "free";
    document.querySelectorAll("#removals input").forEach((el) => { el.checked = Number(el.dataset.index) === state.removal; });
    document.getElementById("hidden-list").textContent = hide.size ? "hidden: " + Array.from(hide).join(", ") : "";
    scene.draw();
    if (cspace) {
      const path = [];
      for (let f = 0; f < m.frames; f++) path.push(...cube3(Array.from(m.configs.slice(f * dof, (f + 1) * dof))));
      cspace.setPoints(cs.path, new Float32Array(path), new Float32Array(path.length).fill(0.15));
      cspace.setPoints(cs.marks, new Float32Array(cube3(D.start).concat(cube3(D.goal), cube3(q))),
        new Float32Array([0.2, 0.8, 0.2, 0.95, 0.75, 0.05, 0.1, 0.1, 0.1]));
      cspace.draw();
    }
  }
  slider.addEventListener("input", () => { state.frame = Number(slider.value); render(); });
  const play = document.getElementById("play");
  play.addEventListener("click", () => {
    if (state.playing) { clearInterval(state.playing); state.playing = null; play.textContent = "▶ play"; return; }
    play.textContent = "❚❚ pause";
    state.playing = setInterval(() => {
      const m = motions[state.motion];
      state.frame = (state.frame + 1) % m.frames;
      render();
    }, 60);
  });
  document.querySelectorAll("#removals input").forEach((el) => {
    el.addEventListener("change", () => {
      const i = Number(el.dataset.index);
      state.removal = el.checked ? i : -1;
      const r = state.removal >= 0 ? D.removals[state.removal] : null;
      state.motion = r && r.motion >= 0 ? r.motion : 0;
      state.frame = 0;
      render();
    });
  });
  if (cspace) {
    document.querySelectorAll(".joint-select").forEach((sel, k) => {
      D.joints.forEach((name, j) => {
        const o = document.createElement("option");
        o.value = String(j); o.textContent = "q" + j + " " + name;
        sel.appendChild(o);
      });
      sel.value = String(cs.joints[k]);
      sel.addEventListener("change", () => { cs.joints[k] = Number(sel.value); updateCloud(); render(); });
    });
    updateCloud();
  }

  // ------------------------------------------------------------------------ hover names
  const tip = document.getElementById("tooltip");
  let hoverPending = false;
  scene.canvas.addEventListener("mousemove", (e) => {
    if (hoverPending) return;
    hoverPending = true;
    requestAnimationFrame(() => {
      hoverPending = false;
      const r = scene.canvas.getBoundingClientRect();
      const id = scene.pick(Math.round(e.clientX - r.left), Math.round(e.clientY - r.top));
      if (id < 0 || id >= names.length) { tip.style.display = "none"; return; }
      tip.textContent = names[id];
      tip.style.display = "block";
      tip.style.left = (e.clientX + 12) + "px";
      tip.style.top = (e.clientY + 12) + "px";
    });
  });
  scene.canvas.addEventListener("mouseleave", () => { tip.style.display = "none"; });

  render();
  // for scripts and tests: what is drawn now
  window.nopathReport = {
    frame: () => state.frame,
    setFrame: (k) => { state.frame = k; render(); },
    motion: () => motions[state.motion].label,
    hidden: () => hiddenNames().slice(),
    shown: () => shownNames().slice(),
    visibleObstacles: () => D.obstacles.filter((o, i) => obstacleItems[i].visible).map((o) => o.name),
    pick: (x, y) => { const id = scene.pick(x, y); return id < 0 ? null : names[id]; },
  };
  requestAnimationFrame(() => requestAnimationFrame(() => { document.body.dataset.ready = "1"; }));
})();
