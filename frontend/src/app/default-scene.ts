/** The scene the lab opens with when no link or preset names one. */
export const DEFAULT_SCENE = {
  format: 'lightlab-scene/1',
  title: 'Two lights on a sphere, a torus and a floor',
  viewport: { width: 512, height: 512 },
  clear_color: [0.06, 0.07, 0.09, 1],
  camera: { eye: [0, 1.2, 5.6], center: [0, -0.1, 0], fovy: 42 },
  lights: [
    { position: [2, 3, 3, 1], specular: [1, 1, 1, 1] },
    { position: [-1, 0.5, 1, 0], diffuse: [0.25, 0.3, 0.55, 1], specular: [0.3, 0.3, 0.5, 1] },
  ],
  objects: [
    {
      name: 'sphere', mesh: { primitive: 'sphere', slices: 48, stacks: 24 },
      transform: [{ translate: [-0.7, 0, 0] }],
      material: { diffuse: [0.2, 0.45, 0.9, 1], specular: [1, 1, 1, 1], shininess: 40 },
    },
    {
      name: 'torus', mesh: { primitive: 'torus', sides: 24, rings: 48 },
      transform: [{ translate: [1.1, 0, 0] }, { rotate: [60, 1, 0, 0] }],
      material: { diffuse: [0.9, 0.6, 0.2, 1], specular: [0.5, 0.5, 0.5, 1], shininess: 20 },
    },
    {
      name: 'floor', mesh: { primitive: 'plane', width: 5, depth: 5, nx: 20, nz: 20 },
      transform: [{ translate: [0, -1, 0] }],
      material: { diffuse: [0.55, 0.55, 0.5, 1] },
    },
  ],
};
