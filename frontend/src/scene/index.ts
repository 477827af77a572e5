/** The scene format in the browser: generated types, defaults from the schema, validation. */
export { FORMAT, SceneError, parseScene, parseSceneText, decodeSceneText, validateScene, formatPath } from './validate';
export { fillModel } from './defaults';
export type * from './filled';
