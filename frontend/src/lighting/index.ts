/** The lighting equation, one function per term (the mirror of the shader's lighting chunks). */
export * from './equation';
