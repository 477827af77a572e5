/** Types of gen-types.mjs, for the staleness test. */
export const SCHEMA_PATH: string;
export const TYPES_PATH: string;
export function toDraft07(node: unknown, isProperty?: boolean): unknown;
export function generateTypes(): Promise<string>;
