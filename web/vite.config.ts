import { defineConfig } from 'vitest/config';

// Static build served by bisnavd from a fixed file list: relative asset URLs, no CDN, no external fonts.
// `BISNAV_DEV_SERVER=http://127.0.0.1:8080 npm run dev` proxies the API to a running bisnavd.
const target = process.env.BISNAV_DEV_SERVER ?? 'http://127.0.0.1:8080';

export default defineConfig({
  base: './',
  build: {
    outDir: 'dist',
    emptyOutDir: true,
    assetsInlineLimit: 0,
    sourcemap: false,
    target: 'es2020',
  },
  server: {
    proxy: {
      '/api': { target, ws: true, changeOrigin: false },
      '/metrics': { target },
    },
  },
  test: {
    include: ['test/**/*.test.ts'],
    environment: 'node',
  },
});
