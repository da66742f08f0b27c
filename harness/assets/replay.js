// The 3D replay of one table of a sweep: the arm of every method as its collision shapes (or
// its link capsules under the capsule model), the robot's fixed body, the
// obstacles, the target circle and its teaching points, and each method's tool trace, with
// play/pause, speed, a time slider, a method selector (one arm, or all as ghosts) and an
// orbiting camera. Data: window.REPLAY_GZIP, the JSON written into the page by
// harness/src/report/replay.rs, gzipped and in base64 (a page's data was a fifth as large
// for it), inflated here by the browser's own DecompressionStream; window.REPLAY, the same
// JSON as it is, is read too (joint angles at 20 Hz, the chain's joint frames and capsules);
// forward kinematics in replay_fk.js. Classic scripts only, so that the page works from file://.
(function () {
  "use strict";
  if (window.REPLAY) {
    start(window.REPLAY);
  } else {
    const bytes = Uint8Array.from(atob(window.REPLAY_GZIP), (c) => c.charCodeAt(0));
    const inflated = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
    new Response(inflated)
      .text()
      .then((text) => start(JSON.parse(text)))
      .catch((e) => {
        document.getElementById("readout").textContent = "cannot read this page's data: " + e;
        throw e;
      });
  }

  function start(data) {
    const THREE = window.THREE;
    const fk = window.ReplayFk;
    // Joint angles arrive as whole multiples of q_unit_rad, frame-to-frame differences.
    for (const m of data.methods) {
      const n = data.chain.joints.length;
      const acc = new Array(n).fill(0);
      m.q = [];
      for (let i = 0; i < m.q_delta.length; i += n) {
        for (let j = 0; j < n; j++) acc[j] += m.q_delta[i + j];
        m.q.push(acc.map((v) => v * data.q_unit_rad));
      }
      m.err_mm = m.err.map((v) => v * data.err_unit_mm);
    }
    const palette = [0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728, 0x9467bd, 0x8c564b, 0xe377c2, 0x7f7f7f];

    const canvas = document.getElementById("view");
    const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    renderer.setPixelRatio(1);
    const scene = new THREE.Scene();
    scene.background = new THREE.Color(0xf4f4f4);
    const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 20);
    camera.up.set(0, 0, 1);
    scene.add(new THREE.AmbientLight(0xffffff, 0.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(2, -3, 4);
    scene.add(sun);
    const grid = new THREE.GridHelper(2, 20, 0xbbbbbb, 0xdddddd);
    grid.rotation.x = Math.PI / 2;
    scene.add(grid);
    scene.add(new THREE.AxesHelper(0.15));

    // Triangles (flat vertex and index lists) as a three.js geometry.
    function triangles(vertices, indices) {
      const g = new THREE.BufferGeometry();
      g.setAttribute("position", new THREE.Float32BufferAttribute(vertices, 3));
      g.setIndex(indices);
      return g;
    }
    // A 4x4 row-major pose as a three.js matrix.
    function matrix(p) {
      return new THREE.Matrix4().set(...p);
    }

    // Obstacles: every part an oriented box, a mesh obstacle's pieces as themselves.
    const obstacleMaterial = new THREE.MeshStandardMaterial({ color: 0x8a6d3b, transparent: true, opacity: 0.55, flatShading: true });
    for (const part of data.obstacles) {
      if (part.vertices) {
        scene.add(new THREE.Mesh(triangles(part.vertices, part.indices), obstacleMaterial));
        continue;
      }
      const [hx, hy, hz] = part.half_extents;
      const mesh = new THREE.Mesh(new THREE.BoxGeometry(2 * hx, 2 * hy, 2 * hz), obstacleMaterial);
      const r = part.rotation; // row-major 3x3
      const m = new THREE.Matrix4().set(r[0], r[1], r[2], part.centre[0], r[3], r[4], r[5], part.centre[1], r[6], r[7], r[8], part.centre[2], 0, 0, 0, 1);
      mesh.applyMatrix4(m);
      scene.add(mesh);
    }

    // The target path (a closed loop unless `closed` is false) and its teaching points.
    const circle = new THREE.BufferGeometry();
    circle.setAttribute("position", new THREE.Float32BufferAttribute(data.circle.flat(), 3));
    const PathLine = data.closed === false ? THREE.Line : THREE.LineLoop;
    scene.add(new PathLine(circle, new THREE.LineBasicMaterial({ color: 0x000000 })));
    for (const p of data.teaching_points) {
      const dot = new THREE.Mesh(new THREE.SphereGeometry(0.006, 12, 8), new THREE.MeshBasicMaterial({ color: 0x000000 }));
      dot.position.set(p[0], p[1], p[2]);
      scene.add(dot);
    }

    // The robot's fixed collision shapes (its body, where the verdict checks them), once.
    const shapes = data.chain.shapes || null;
    const geometries = shapes ? shapes.map((s) => triangles(s.vertices, s.indices)) : [];
    if (shapes) {
      const bodyMaterial = new THREE.MeshStandardMaterial({ color: 0x999999, transparent: true, opacity: 0.6, flatShading: true });
      shapes.forEach((s, k) => {
        if (s.body !== null) return;
        const mesh = new THREE.Mesh(geometries[k], bodyMaterial);
        mesh.applyMatrix4(matrix(s.pose));
        scene.add(mesh);
      });
    }

    // One arm per method: its collision shapes (or a capsule per link segment, the capsule
    // model); and its tool trace.
    const frames = data.t.length;
    const up = new THREE.Vector3(0, 1, 0);
    const arms = data.methods.map((method, k) => {
      const colour = palette[k % palette.length];
      const material = new THREE.MeshStandardMaterial({ color: colour, transparent: true, opacity: 0.9, flatShading: !!shapes });
      const group = new THREE.Group();
      const capsules = shapes ? [] : data.chain.segments.map((s) => {
        const length = Math.hypot(s.end[0] - s.start[0], s.end[1] - s.start[1], s.end[2] - s.start[2]);
        const mesh = new THREE.Mesh(new THREE.CapsuleGeometry(data.chain.radius, length, 4, 12), material);
        group.add(mesh);
        return { mesh, segment: s };
      });
      const moving = [];
      if (shapes) {
        shapes.forEach((s, j) => {
          if (s.body === null) return;
          const mesh = new THREE.Mesh(geometries[j], material);
          mesh.matrixAutoUpdate = false;
          group.add(mesh);
          moving.push({ mesh, shape: s });
        });
      }
      scene.add(group);
      const tips = [];
      for (let i = 0; i < frames; i++) {
        const tip = fk.bodyPoses(data.chain, method.q[i]).tip;
        tips.push(tip[3], tip[7], tip[11]);
      }
      const trace = new THREE.BufferGeometry();
      trace.setAttribute("position", new THREE.Float32BufferAttribute(tips, 3));
      const line = new THREE.Line(trace, new THREE.LineBasicMaterial({ color: colour }));
      scene.add(line);
      return { method, group, capsules, moving, material, line };
    });

    function pose(arm, i) {
      const { bodies } = fk.bodyPoses(data.chain, arm.method.q[i]);
      for (const m of arm.moving) {
        m.mesh.matrix.copy(matrix(fk.multiply(bodies[m.shape.body], m.shape.pose)));
        m.mesh.matrixWorldNeedsUpdate = true;
      }
      for (const c of arm.capsules) {
        const a = fk.apply(bodies[c.segment.body], c.segment.start);
        const b = fk.apply(bodies[c.segment.body], c.segment.end);
        const dir = new THREE.Vector3(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
        const len = dir.length();
        c.mesh.position.set((a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2);
        if (len > 1e-12) c.mesh.quaternion.setFromUnitVectors(up, dir.divideScalar(len));
      }
    }

    // Controls.
    const slider = document.getElementById("time");
    const select = document.getElementById("method");
    const play = document.getElementById("play");
    const speed = document.getElementById("speed");
    const readout = document.getElementById("readout");
    slider.max = String(frames - 1);
    data.methods.forEach((m, k) => {
      const option = document.createElement("option");
      option.value = String(k);
      option.textContent = m.label;
      select.appendChild(option);
    });
    let frame = 0;
    let playing = false;
    let last = null;
    let clock = 0; // simulated time since the first frame [s]
    const step = frames > 1 ? data.t[1] - data.t[0] : 0.05;

    function show() {
      const which = select.value;
      arms.forEach((arm, k) => {
        const visible = which === "all" || which === String(k);
        arm.group.visible = visible;
        arm.line.visible = visible;
        arm.material.opacity = which === "all" ? 0.45 : 0.95;
        if (visible) pose(arm, frame);
      });
      slider.value = String(frame);
      const lines = arms
        .filter((arm, k) => which === "all" || which === String(k))
        .map((arm) => `${arm.method.label}: ${arm.method.err_mm[frame].toFixed(3)} mm`);
      readout.textContent = `t = ${data.t[frame].toFixed(2)} s; error ${lines.join(", ")}`;
      renderer.render(scene, camera);
    }

    slider.addEventListener("input", () => { frame = Number(slider.value); clock = frame * step; show(); });
    select.addEventListener("change", show);
    play.addEventListener("click", () => {
      playing = !playing;
      play.textContent = playing ? "pause" : "play";
      if (playing && frame === frames - 1) { frame = 0; clock = 0; }
      last = null;
    });

    // The camera orbits the circle's centre.
    const target = new THREE.Vector3(...data.centre);
    camera.position.set(target.x + 1.3, target.y - 1.1, target.z + 0.7);
    const controls = new THREE.OrbitControls(camera, canvas);
    controls.target.copy(target);
    controls.update();
    controls.addEventListener("change", () => renderer.render(scene, camera));

    function resize() {
      const w = canvas.clientWidth;
      const h = canvas.clientHeight;
      renderer.setSize(w, h, false);
      camera.aspect = w / Math.max(h, 1);
      camera.updateProjectionMatrix();
      show();
    }
    window.addEventListener("resize", resize);

    function tick(now) {
      if (playing) {
        if (last !== null) {
          clock += ((now - last) / 1000) * Number(speed.value);
          const next = Math.min(frames - 1, Math.floor(clock / step));
          if (next !== frame) { frame = next; show(); }
          if (frame === frames - 1) { playing = false; play.textContent = "play"; }
        }
        last = now;
      }
      requestAnimationFrame(tick);
    }
    resize();
    requestAnimationFrame(tick);
    window.replayReady = true;
  }
})();
