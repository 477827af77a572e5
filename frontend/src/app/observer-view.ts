/**
 * The observer on the page: where the observer stands (the page's own state, never the scene's:
 * it is not undone, not saved, and starts again for each scene opened), the orbit of the observer
 * by mouse, touch and keyboard on the image, and a light dragged by its gizmo in the observer's
 * image, which changes that light's GL_POSITION in its own frame (one undo step per drag).
 */
import { transformPoint, viewMatrix } from '../transforms';
import type { FilledScene, Vec3, Vec4 } from '../scene';
import { add, length, scale, sub, unit } from '../vectors';
import { ARROW_LENGTH } from './gizmos';
import { defaultObserver, dragInPlane, observerScene, positionInFrame, worldLight, type PerspectiveCamera } from './observer';
import type { Grab, OrbitTarget } from './orbit-input';

export interface ObserverHost {
  scene(): FilledScene;
  /** the scene as it was opened: a new one puts the observer back at its start */
  opened(): FilledScene;
  /** the observer moved: draw its image and the overlay again */
  moved(): void;
  /** image height in pixels and its height on screen in CSS pixels */
  scale(): { imageHeight: number; cssHeight: number };
  /** the light whose gizmo is at (x, y) CSS pixels on the image, or null */
  lightAt(x: number, y: number): number | null;
  selectLight(light: number): void;
  /** set GL_LIGHTi's position, as part of `gesture` */
  setPosition(light: number, position: Vec4, gesture: string): void;
  end(gesture: string): void;
  tell(text: string): void;
}

let drags = 0;

export class ObserverView {
  private camera: PerspectiveCamera | null = null;
  private placedFor: FilledScene | null = null;

  constructor(private readonly host: ObserverHost) {}

  /** Where the observer stands now. */
  observer(): PerspectiveCamera {
    const opened = this.host.opened();
    if (this.camera === null || this.placedFor !== opened) {
      this.camera = defaultObserver(opened);
      this.placedFor = opened;
    }
    return this.camera;
  }

  /** The scene as the observer sees it. */
  observed(): FilledScene {
    return observerScene(this.host.scene(), this.observer());
  }

  reset(): void {
    this.camera = defaultObserver(this.host.opened());
    this.placedFor = this.host.opened();
    this.host.moved();
  }

  /** The image's orbit target while the image shows the observer: the observer moves, the scene does not. */
  readonly target: OrbitTarget = {
    camera: () => this.observer(),
    scale: () => this.host.scale(),
    set: (camera) => {
      if (camera.projection !== 'perspective') return;
      this.camera = camera;
      this.host.moved();
    },
    end: () => undefined,
    home: () => { this.reset(); },
    click: (x, y) => {
      const light = this.host.lightAt(x, y);
      if (light === null) {
        this.host.tell('Drag to walk around; drag a light\'s dot to move that light.');
        return;
      }
      this.host.selectLight(light);
    },
    grab: (x, y) => this.grab(x, y),
  };

  /** Press on a light's gizmo: its drag moves the light across the observer's image, at the depth it had. */
  private grab(x: number, y: number): Grab | null {
    const light = this.host.lightAt(x, y);
    if (light === null) return null;
    const scene = this.host.scene();
    const source = scene.lights[light];
    if (source === undefined) return null;
    const observed = this.observed();
    const observer = this.observer();
    const view = viewMatrix(scene);
    const [wx, wy, wz, w] = worldLight(source, view).position;
    // what is dragged: a positional light's point, a directional light's arrow tail
    const directional = w === 0;
    const reach = ARROW_LENGTH * (length(sub(observer.eye, observer.center)) || 1);
    const through: Vec3 = directional ? add(observer.center, scale(unit([wx, wy, wz]), reach)) : [wx / w, wy / w, wz / w];
    const ze = transformPoint(viewMatrix(observed), [...through, 1])[2];
    if (ze >= -observer.near) return null;  // behind the observer: nothing on the image to drag
    const gesture = `light-drag#${++drags}`;
    this.host.selectLight(light);
    return {
      move: (mx, my) => {
        const { imageHeight, cssHeight } = this.host.scale();
        const k = cssHeight > 0 ? imageHeight / cssHeight : 1;
        const to = dragInPlane(observed, through, mx * k, my * k);
        const now = this.host.scene().lights[light];
        if (now === undefined) return;
        const target = directional ? sub(to, observer.center) : to;
        this.host.setPosition(light, positionInFrame(now, view, target), gesture);
      },
      end: () => { this.host.end(gesture); },
    };
  }
}
