/**
 * OpenGL 1.x calls as C source text: the numbers and vectors a control's call shows
 * (`glLightf(GL_LIGHT0, GL_SPOT_CUTOFF, 30.0);`), written so that the line compiles as C99.
 */

/** A C float literal of `x`: integers get `.0`, others their shortest round-trip form (`1e-7` is C too). */
export function cFloat(x: number): string {
  const s = String(x);
  return Number.isInteger(x) && !s.includes('e') ? `${s}.0` : s;
}

/** `(GLfloat[]){1.0, 0.5, 0.0, 1.0}`: a C99 compound literal, what a `glLightfv` takes. */
export function cVector(v: readonly number[]): string {
  return `(GLfloat[]){${v.map(cFloat).join(', ')}}`;
}

/** `GL_TRUE` / `GL_FALSE`. */
export function cBool(b: boolean): string {
  return b ? 'GL_TRUE' : 'GL_FALSE';
}

/** `glEnable(CAP);` or `glDisable(CAP);`. */
export function enableCall(cap: string, on: boolean): string {
  return `${on ? 'glEnable' : 'glDisable'}(${cap});`;
}

/** `GL_LIGHT3`. */
export function lightName(i: number): string {
  return `GL_LIGHT${i}`;
}
