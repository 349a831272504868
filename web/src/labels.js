// Text labels over the 3D view (the segment names): DOM elements moved to their points' screen
// positions each frame. Cheaper to start than textured sprites (no canvas textures to upload, no
// sprite shader to compile, which software WebGL pays at the first frame) and as sharp as the
// page's own text. They keep their pixel size at any distance.
import * as THREE from 'three';

export class LabelLayer {
  /** host: an element laid over the canvas (position: absolute, inset 0); items: [{text, p_W}]. */
  constructor(host, items) {
    host.replaceChildren();
    this.items = items.map(({ text, p_W }) => {
      const el = document.createElement('span');
      el.className = 'label';
      el.textContent = text;
      host.appendChild(el);
      return { el, p_W, placed: '' };
    });
    this.ndc = new THREE.Vector3();
  }

  /** Places every label where `camera` projects its point on a w x h px canvas. */
  update(camera, w, h) {
    for (const item of this.items) {
      const v = this.ndc.copy(item.p_W).project(camera);
      // Behind the camera or beyond the far plane the projection is meaningless: hide.
      const inView = v.z > -1 && v.z < 1 && Math.abs(v.x) < 1.5 && Math.abs(v.y) < 1.5;
      const placed = inView
        ? `translate(${((v.x + 1) * w / 2).toFixed(1)}px, ${((1 - v.y) * h / 2).toFixed(1)}px) translate(-50%, -50%)`
        : 'none';
      // Only when it changed: a style write invalidates the page's style even if equal.
      if (placed === item.placed) continue;
      item.placed = placed;
      item.el.style.display = inView ? '' : 'none';
      if (inView) item.el.style.transform = placed;
    }
  }
}
