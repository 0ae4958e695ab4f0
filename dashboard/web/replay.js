// The replay's 3D view: the robot and the target drawn with three.js (Debian's libjs-three, r111)
// from the `chainlab model` JSON (shapes and sizes) and a trace's per-step poses (positions and ODE
// quaternions, body frame -> world). World frame as in docs/model.md: x forward, y left, z up.
"use strict";

const Replay3D = (() => {
  const COLOURS = { body: 0x1f5fbf, leg: 0x555555, claw: 0xe08a1e, target: 0xc0392b, sensor: 0xf1c40f, ground: 0xb9c7b0 };
  let renderer = null, scene = null, camera = null, controls = null;
  let meshes = {}, trace = null, backOffset = null, clock = null;
  let row = 0, simTime = 0, playing = false, speed = 1, listeners = [];
  const state = { ready: false, frames: 0, drawn: 0 };

  function colourOf(name) {
    if (name === "main_body") return COLOURS.body;
    if (name.includes("leg")) return COLOURS.leg;
    return COLOURS.claw;
  }

  // A capsule along the local z axis: a cylinder of `length` and two hemispherical ends (r111 has
  // no CapsuleGeometry).
  function capsule(radius, length, material) {
    const group = new THREE.Group();
    const tube = new THREE.Mesh(new THREE.CylinderGeometry(radius, radius, length, 16), material);
    tube.rotation.x = Math.PI / 2;  // three's cylinder runs along y
    group.add(tube);
    for (const end of [-1, 1]) {
      const cap = new THREE.Mesh(new THREE.SphereGeometry(radius, 16, 10), material);
      cap.position.z = end * length / 2;
      group.add(cap);
    }
    return group;
  }

  function partMesh(part) {
    const material = new THREE.MeshLambertMaterial({ color: colourOf(part.name) });
    if (part.shape === "box") return new THREE.Mesh(new THREE.BoxGeometry(...part.size), material);
    if (part.shape === "sphere") return new THREE.Mesh(new THREE.SphereGeometry(part.radius, 16, 12), material);
    if (part.shape === "capsule") return capsule(part.radius, part.length, material);
    return null;
  }

  // Sets up the renderer in `container` (once).
  function init(container) {
    if (renderer) return true;
    try {
      renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    } catch (e) {
      container.textContent = "This browser cannot draw WebGL: " + e.message;
      return false;
    }
    renderer.setSize(container.clientWidth, container.clientHeight);
    renderer.setClearColor(0xdde6ee);
    container.appendChild(renderer.domElement);
    camera = new THREE.PerspectiveCamera(40, container.clientWidth / container.clientHeight, 0.1, 200);
    camera.up.set(0, 0, 1);
    controls = new THREE.OrbitControls(camera, renderer.domElement);
    clock = new THREE.Clock();
    requestAnimationFrame(tick);
    return true;
  }

  // Builds the scene for `model` (the `chainlab model` JSON) and `data` (the replay's trace JSON).
  function load(model, data) {
    scene = new THREE.Scene();
    scene.add(new THREE.AmbientLight(0xffffff, 0.55));
    const sun = new THREE.DirectionalLight(0xffffff, 0.6);
    sun.position.set(-4, -8, 12);
    scene.add(sun);
    const ground = new THREE.Mesh(new THREE.PlaneGeometry(60, 60), new THREE.MeshLambertMaterial({ color: COLOURS.ground }));
    scene.add(ground);
    const grid = new THREE.GridHelper(60, 60, 0x889988, 0x99aa99);
    grid.rotation.x = Math.PI / 2;
    grid.position.z = 0.002;
    scene.add(grid);
    meshes = {};
    for (const part of model.parts) {
      if (!data.bodies[part.name]) continue;
      const mesh = partMesh(part);
      if (mesh) { meshes[part.name] = mesh; scene.add(mesh); }
    }
    if (data.bodies.target && model.target) {
      meshes.target = new THREE.Mesh(new THREE.BoxGeometry(...model.target.size),
                                     new THREE.MeshLambertMaterial({ color: COLOURS.target }));
      scene.add(meshes.target);
    }
    const main = model.parts.find((p) => p.name === "main_body");
    backOffset = null;
    if (model.back_sensor && main) {
      backOffset = new THREE.Vector3(model.back_sensor[0] - main.centre[0], model.back_sensor[1] - main.centre[1],
                                     model.back_sensor[2] - main.centre[2]);
      meshes.back_sensor = new THREE.Mesh(new THREE.SphereGeometry(0.07, 12, 8), new THREE.MeshLambertMaterial({ color: COLOURS.sensor }));
      scene.add(meshes.back_sensor);
    }
    trace = data;
    // Look from the front left at the stretch between the robot and the target.
    const t0 = data.bodies.target ? data.bodies.target.slice(0, 3) : [2.5, 0, 0.7];
    const mid = new THREE.Vector3(t0[0] / 2, 0, 0.8);
    camera.position.set(mid.x + 1.5, mid.y - 7.5 - 0.6 * t0[0], 4.5);
    controls.target.copy(mid);
    controls.update();
    state.frames = data.rows;
    state.drawn = 0;
    state.ready = true;
    seek(0);
  }

  function place(name, i) {
    const mesh = meshes[name], pose = trace.bodies[name];
    if (!mesh || !pose) return;
    const k = 7 * i;
    mesh.position.set(pose[k], pose[k + 1], pose[k + 2]);
    mesh.quaternion.set(pose[k + 4], pose[k + 5], pose[k + 6], pose[k + 3]);  // ODE (w, x, y, z)
  }

  // Shows row `i` of the trace.
  function seek(i) {
    if (!trace) return;
    row = Math.max(0, Math.min(trace.rows - 1, i));
    simTime = trace.time[row];
    for (const name of Object.keys(meshes)) if (name !== "back_sensor") place(name, row);
    if (backOffset && meshes.main_body) {
      meshes.back_sensor.position.copy(backOffset).applyQuaternion(meshes.main_body.quaternion).add(meshes.main_body.position);
    }
    for (const f of listeners) f(row);
  }

  function tick() {
    requestAnimationFrame(tick);
    const dt = clock.getDelta();
    if (!scene) return;
    if (playing && trace) {
      simTime += dt * speed;
      let i = row;
      while (i + 1 < trace.rows && trace.time[i + 1] <= simTime) ++i;
      if (i !== row) seek(i);
      if (row >= trace.rows - 1) setPlaying(false);
    }
    controls.update();
    renderer.render(scene, camera);
    state.drawn += 1;
  }

  function setPlaying(on) {
    playing = on && !!trace;
    if (playing && trace && row >= trace.rows - 1) seek(0);
    for (const f of listeners) f(row);
  }

  return {
    init, load, seek, state,
    play: () => setPlaying(true),
    pause: () => setPlaying(false),
    playing: () => playing,
    setSpeed: (s) => { speed = s; },
    row: () => row,
    onFrame: (f) => listeners.push(f),
  };
})();
