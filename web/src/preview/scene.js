// SPDX-License-Identifier: MIT
//
// The stage: renderer, camera orbiting and following the selected agent, lights and the floor
// (the plane y = 0, with a metre grid for scale), and the conversions between the page's pixels
// and the world that picking and the test hooks need.

import {
  CanvasTexture, Color, DirectionalLight, Fog, HemisphereLight, Mesh, MeshBasicMaterial,
  PerspectiveCamera, Plane, PlaneGeometry, Raycaster, RepeatWrapping, Scene, SRGBColorSpace,
  Vector2, Vector3, WebGLRenderer,
} from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const SKY = new Color('#cfd8e3');
const FLOOR_M = 400;
const TARGET_HEIGHT = 0.9; // the camera looks at about hip height

// Software rasterisers (SwiftShader, llvmpipe) pay dearly for every pixel: they get no
// multisampling and plainer texture filtering. The renderer is asked of a throwaway context,
// since antialiasing is chosen when the real one is made. Browsers that mask its name in
// RENDERER (Chrome) tell it by the debug extension.
function softwareRenderer() {
  const gl = document.createElement('canvas').getContext('webgl2');
  if (!gl) return false;
  let name = gl.getParameter(gl.RENDERER);
  if (name === 'WebKit WebGL') {
    const info = gl.getExtension('WEBGL_debug_renderer_info');
    if (info) name = gl.getParameter(info.UNMASKED_RENDERER_WEBGL);
  }
  gl.getExtension('WEBGL_lose_context')?.loseContext();
  return /swiftshader|llvmpipe|softpipe|software/i.test(name);
}

// A 1 m grid cell, painted here (nothing is fetched) and repeated over the floor. A texture
// rather than grid lines: it is filtered at a distance, and long lines crossing the camera's
// plane are dropped by some software rasterisers.
function gridTexture(renderer, software) {
  const canvas = document.createElement('canvas');
  canvas.width = canvas.height = 128;
  const g = canvas.getContext('2d');
  g.fillStyle = '#dfddd7';
  g.fillRect(0, 0, 128, 128);
  g.fillStyle = '#b7b3aa';
  g.fillRect(0, 0, 128, 2);
  g.fillRect(0, 0, 2, 128);
  const texture = new CanvasTexture(canvas);
  texture.colorSpace = SRGBColorSpace;
  texture.wrapS = texture.wrapT = RepeatWrapping;
  texture.repeat.set(FLOOR_M, FLOOR_M);
  texture.anisotropy = software ? 1 : Math.min(8, renderer.capabilities.getMaxAnisotropy());
  return texture;
}

export class View {
  constructor(canvas) {
    this.canvas = canvas;
    const software = softwareRenderer();
    this.renderer = new WebGLRenderer({ canvas, antialias: !software });
    this.renderer.setPixelRatio(software ? 1 : Math.min(window.devicePixelRatio, 2));
    this.scene = new Scene();
    this.scene.background = SKY;
    this.scene.fog = new Fog(SKY, 35, 110);

    this.camera = new PerspectiveCamera(50, 1, 0.05, 300);
    this.camera.position.set(-2.5, 3.5, 5); // in front of the first walk, to its left

    this.scene.add(new HemisphereLight('#f4f7ff', '#6b665c', 1.6));
    const sun = new DirectionalLight('#ffffff', 1.8);
    sun.position.set(4, 10, 3);
    this.scene.add(sun);

    const floor = new Mesh(new PlaneGeometry(FLOOR_M, FLOOR_M).rotateX(-Math.PI / 2),
      // Unlit, as a flat floor under these lights is evenly lit anyway; pushed back in depth so
      // that the marks just above it never fight it.
      new MeshBasicMaterial({ map: gridTexture(this.renderer, software), polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 4 }));
    this.scene.add(floor);

    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.target.set(0, TARGET_HEIGHT, 0);
    this.controls.enableDamping = true;
    this.controls.minDistance = 1.5;
    this.controls.maxDistance = 80;
    this.controls.maxPolarAngle = Math.PI * 0.48; // stay above the floor

    this._floor = new Plane(new Vector3(0, 1, 0), 0);
    this._raycaster = new Raycaster();
    this._ndc = new Vector2();
    this._v = new Vector3();
    this.resize();
    window.addEventListener('resize', () => this.resize());
  }

  resize() {
    this.renderer.setSize(window.innerWidth, window.innerHeight);
    this.camera.aspect = window.innerWidth / window.innerHeight;
    this.camera.updateProjectionMatrix();
  }

  // Moves the orbit target (and the camera with it) smoothly towards the point (x, z).
  follow(x, z, dt) {
    const k = 1 - Math.exp(-3 * dt);
    const d = this._v.set(x, TARGET_HEIGHT, z).sub(this.controls.target).multiplyScalar(k);
    this.controls.target.add(d);
    this.camera.position.add(d);
  }

  // Puts the camera `distance` from its target, keeping the direction it looks from.
  zoomTo(distance) {
    const d = this._v.copy(this.camera.position).sub(this.controls.target).setLength(distance);
    this.camera.position.copy(this.controls.target).add(d);
  }

  render() {
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
  }

  // The ray under the page point (clientX, clientY).
  ray(clientX, clientY) {
    const r = this.canvas.getBoundingClientRect();
    this._ndc.set(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
    this._raycaster.setFromCamera(this._ndc, this.camera);
    return this._raycaster;
  }

  // The floor point under (clientX, clientY) into out, or null when the ray misses it.
  floorPoint(clientX, clientY, out) {
    return this.ray(clientX, clientY).ray.intersectPlane(this._floor, out);
  }

  // [clientX, clientY] of a world point, in the page's CSS pixels.
  worldToScreen(x, y, z) {
    const r = this.canvas.getBoundingClientRect();
    this.camera.updateMatrixWorld();
    const p = this._v.set(x, y, z).project(this.camera);
    return [r.left + ((p.x + 1) / 2) * r.width, r.top + ((1 - p.y) / 2) * r.height];
  }
}
