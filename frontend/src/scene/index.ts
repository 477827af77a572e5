/** The scene format in the browser: generated types, defaults from the schema, validation. */
export { FORMAT, SceneError, parseScene, parseSceneText, decodeSceneText, validateScene, formatPath } from './validate';
export { defaultAt, defaultLight, fieldAt, fillModel, type FieldAt, type ScenePath } from './defaults';
export type * from './filled';
export type { SchemaNode } from './schema';
