/**
 * The orbit camera: turning the viewpoint around the point looked at, zooming and panning, as
 * changes of the scene's own camera (gluLookAt's eye, center, up; glOrtho's box), so that a share
 * link keeps the view. Only the camera changes: a light in the `eye` frame stays where it is
 * relative to the viewer, a `world` light stays in the scene, exactly as in OpenGL.
 *
 * Pure functions of the camera; the pointer and keyboard handling is in orbit-input.ts.
 */
import type { FilledCamera, Vec3 } from '../scene';
import { add, cross, dot, length, scale, sub, unit } from '../vectors';

const DEG = Math.PI / 180;
/** the eye never comes closer than this to the up axis (gluLookAt needs up off the view direction) */
const MIN_POLAR = 1 * DEG;


/** Numbers as a person would type them: 6 decimals, so that links and the JSON stay readable. */
function tidy(x: number): number {
  const r = Math.round(x * 1e6) / 1e6;
  return Object.is(r, -0) ? 0 : r;
}
const tidy3 = (v: Vec3): Vec3 => [tidy(v[0]), tidy(v[1]), tidy(v[2])];

/**
 * Turn the eye around `center`: `azimuth` degrees about the up axis (right-handed: positive turns
 * the eye counter-clockwise seen from above), `elevation` degrees towards up. The distance and the
 * up vector stay; the eye stops 1 degree short of the up axis.
 */
export function orbit(camera: FilledCamera, azimuth: number, elevation: number): FilledCamera {
  const up = unit(camera.up);
  const offset = sub(camera.eye, camera.center);
  const d = length(offset);
  const vertical = dot(offset, up);
  const horizontal = sub(offset, scale(up, vertical));
  if (length(horizontal) < 1e-12 * d) return camera;  // on the up axis: not a valid camera anyway
  const e1 = unit(horizontal);
  const e2 = cross(up, e1);
  const polar = Math.acos(Math.max(-1, Math.min(1, vertical / d)));
  const newPolar = Math.max(MIN_POLAR, Math.min(Math.PI - MIN_POLAR, polar - elevation * DEG));
  const phi = azimuth * DEG;
  const around = add(scale(e1, Math.cos(phi)), scale(e2, Math.sin(phi)));
  const newOffset = add(scale(up, d * Math.cos(newPolar)), scale(around, d * Math.sin(newPolar)));
  return { ...camera, eye: tidy3(add(camera.center, newOffset)) };
}

/**
 * Zoom by `factor` (< 1: closer): a perspective camera moves its eye along the line to `center`;
 * an orthographic one scales its glOrtho box about the box's centre (moving the eye would change
 * nothing on screen).
 */
export function dolly(camera: FilledCamera, factor: number): FilledCamera {
  if (camera.projection === 'ortho') {
    const cx = (camera.left + camera.right) / 2;
    const cy = (camera.bottom + camera.top) / 2;
    return {
      ...camera,
      left: tidy(cx + (camera.left - cx) * factor), right: tidy(cx + (camera.right - cx) * factor),
      bottom: tidy(cy + (camera.bottom - cy) * factor), top: tidy(cy + (camera.top - cy) * factor),
    };
  }
  const offset = sub(camera.eye, camera.center);
  const d = length(offset);
  const next = Math.max(d * factor, 1e-3);
  return { ...camera, eye: tidy3(add(camera.center, scale(offset, next / d))) };
}

/**
 * Slide eye and center together so that the scene follows the pointer: `dx`, `dy` are pixels on
 * an image `height` pixels tall (dx right, dy down), at the depth of `center`.
 */
export function pan(camera: FilledCamera, dx: number, dy: number, height: number): FilledCamera {
  const forward = unit(sub(camera.center, camera.eye));
  const right = unit(cross(forward, camera.up));
  const screenUp = cross(right, forward);
  const d = length(sub(camera.center, camera.eye));
  const unitsPerPixel = camera.projection === 'ortho'
    ? (camera.top - camera.bottom) / height
    : (2 * d * Math.tan((camera.fovy * DEG) / 2)) / height;
  const move = add(scale(right, -dx * unitsPerPixel), scale(screenUp, dy * unitsPerPixel));
  return { ...camera, eye: tidy3(add(camera.eye, move)), center: tidy3(add(camera.center, move)) };
}
