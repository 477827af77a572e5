/// <reference types="vitest/config" />
// Vite builds the browser app from frontend/ into frontend/dist (served by `lightlab serve` at `/`);
// `npm run dev` serves it with /api proxied to the service (LIGHTLAB_API, default 127.0.0.1:8000).
// Vitest runs the unit tests in frontend/tests.
import { defineConfig } from 'vite';

export default defineConfig({
  root: 'frontend',
  base: './',
  build: {
    outDir: 'dist',
    emptyOutDir: true,
    target: 'es2022',
    sourcemap: true,
  },
  server: {
    proxy: { '/api': process.env.LIGHTLAB_API ?? 'http://127.0.0.1:8000' },
  },
  test: {
    root: '.',
    include: ['frontend/tests/**/*.test.ts'],
    environment: 'node',
  },
});
