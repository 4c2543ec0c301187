// The 3D stage: renderer, lights, floor, camera framing the avatar's upper body, orbit controls.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

export class Stage {
  // options: {antialias (default true), pixelRatio (default the device's, at most 2)}
  constructor(container, options = {}) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: options.antialias !== false, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(options.pixelRatio || Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    this.renderer.toneMapping = THREE.NeutralToneMapping;
    this.renderer.toneMappingExposure = 1.0;
    container.appendChild(this.renderer.domElement);

    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xeeeef2);

    this.camera = new THREE.PerspectiveCamera(30, 1, 0.05, 100);
    this.camera.position.set(0, 1.45, 2.2);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0, 1.35, 0);
    this.controls.enableDamping = true;
    this.controls.dampingFactor = 0.15;
    this.controls.minDistance = 0.3;
    this.controls.maxDistance = 12;

    // Lights: a soft sky/ground fill, a warm key from the front right, a cool fill from the front
    // left and a rim light from behind (they move with the avatar's facing, see frame()).
    this.lights = new THREE.Group();
    const hemi = new THREE.HemisphereLight(0xf4f6ff, 0x8a8478, 1.1);
    const key = new THREE.DirectionalLight(0xfff1e0, 2.4);
    key.position.set(1.4, 2.6, 2.4);
    const fill = new THREE.DirectionalLight(0xdde6ff, 0.9);
    fill.position.set(-2.2, 1.6, 1.6);
    const rim = new THREE.DirectionalLight(0xffffff, 1.6);
    rim.position.set(-0.6, 2.4, -2.6);
    for (const l of [key, fill, rim]) {
      l.target.position.set(0, 1.2, 0);
      this.lights.add(l.target);
    }
    this.lights.add(hemi, key, fill, rim);
    this.scene.add(this.lights);

    // A floor that fades out, with a soft contact shadow under the feet.
    const floor = new THREE.Mesh(
      new THREE.CircleGeometry(1.6, 64),
      new THREE.MeshStandardMaterial({ color: 0xdcdce4, roughness: 0.95, metalness: 0 }),
    );
    floor.rotation.x = -Math.PI / 2;
    this.scene.add(floor);
    const shadow = new THREE.Mesh(new THREE.CircleGeometry(0.42, 48), new THREE.MeshBasicMaterial({
      map: radialTexture(), transparent: true, depthWrite: false, opacity: 0.5,
    }));
    shadow.rotation.x = -Math.PI / 2;
    shadow.position.y = 0.002;
    this.scene.add(shadow);
    this.floor = floor;
    this.shadow = shadow;

    this.resize();
    window.addEventListener('resize', () => this.resize());
  }

  resize() {
    const w = this.container.clientWidth || window.innerWidth;
    const h = this.container.clientHeight || window.innerHeight;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / Math.max(1, h);
    this.camera.updateProjectionMatrix();
  }

  // Frames the avatar from the top of its head to its hips, facing it.
  frame(avatar) {
    const facing = avatar.facing();
    avatar.root.updateMatrixWorld(true);
    const box = new THREE.Box3();
    for (const m of avatar.meshes) box.expandByObject(m, m.isSkinnedMesh);
    if (box.isEmpty()) box.set(new THREE.Vector3(-0.3, 0, -0.2), new THREE.Vector3(0.3, 1.7, 0.2));
    const size = box.getSize(new THREE.Vector3());
    const center = box.getCenter(new THREE.Vector3());
    const top = box.max.y;
    let bottom = top - 0.5 * size.y;
    if (avatar.hips) {
      const hy = avatar.hips.getWorldPosition(new THREE.Vector3()).y;
      if (hy > box.min.y && hy < top) bottom = hy - 0.05 * size.y;
    }
    let cx = center.x;
    let cz = center.z;
    if (avatar.head) {
      const hp = avatar.head.getWorldPosition(new THREE.Vector3());
      cx = hp.x;
      cz = hp.z;
    }
    const span = (top - bottom) * 1.2;
    const cy = (top + bottom) / 2 - 0.02 * span; // a little room above the head, and for the status line
    const vfov = THREE.MathUtils.degToRad(this.camera.fov);
    const distV = span / 2 / Math.tan(vfov / 2);
    const hfov = 2 * Math.atan(Math.tan(vfov / 2) * this.camera.aspect);
    const distH = (Math.min(size.x, 0.9 * span) * 1.05) / 2 / Math.tan(hfov / 2);
    const dist = Math.max(distV, distH) + size.z / 2;
    this.camera.position.set(cx, cy + 0.03 * span, cz + facing * dist);
    this.camera.near = Math.max(0.01, dist / 50);
    this.camera.far = dist * 40 + 10;
    this.camera.updateProjectionMatrix();
    this.controls.target.set(cx, cy, cz);
    this.controls.update();
    this.lights.rotation.y = facing > 0 ? 0 : Math.PI;
    const r = Math.max(0.3, Math.max(size.x, size.z) * 0.45);
    this.shadow.scale.setScalar(r / 0.42);
    this.shadow.position.set(center.x, box.min.y + 0.002, center.z);
    this.floor.position.y = box.min.y;
    this.floor.scale.setScalar(Math.max(1, size.y / 1.7));
  }

  render() {
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
  }
}

function radialTexture() {
  const c = document.createElement('canvas');
  c.width = c.height = 128;
  const g = c.getContext('2d');
  const grad = g.createRadialGradient(64, 64, 0, 64, 64, 64);
  grad.addColorStop(0, 'rgba(40,40,55,0.55)');
  grad.addColorStop(0.55, 'rgba(40,40,55,0.25)');
  grad.addColorStop(1, 'rgba(40,40,55,0)');
  g.fillStyle = grad;
  g.fillRect(0, 0, 128, 128);
  const t = new THREE.CanvasTexture(c);
  t.colorSpace = THREE.SRGBColorSpace;
  return t;
}
