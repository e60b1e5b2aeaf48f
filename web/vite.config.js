// Relative asset paths: gust_viz serves dist/ at its root.
import { defineConfig } from 'vite';

export default defineConfig({
  base: './',
  build: {
    outDir: 'dist',
    emptyOutDir: true,
    chunkSizeWarningLimit: 2000, // three.js is one ~700 kB chunk, by design
  },
});
