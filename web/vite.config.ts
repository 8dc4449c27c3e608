import { defineConfig } from 'vitest/config';
import type { Plugin } from 'vite';
import { readdirSync, statSync, writeFileSync } from 'node:fs';
import { join, relative, sep } from 'node:path';

// Writes dist/bisnav-manifest.txt (one relative path per line): bisnavd loads exactly these files
// into memory at start-up (server/http/static_files.hpp), so no request path reaches the disk.
function bisnavManifest(): Plugin {
  let outDir = 'dist';
  return {
    name: 'bisnav-manifest',
    apply: 'build',
    configResolved(c) {
      outDir = c.build.outDir;
    },
    closeBundle() {
      const files: string[] = [];
      const walk = (d: string) => {
        for (const n of readdirSync(d)) {
          const p = join(d, n);
          if (statSync(p).isDirectory()) walk(p);
          else files.push(relative(outDir, p).split(sep).join('/'));
        }
      };
      walk(outDir);
      writeFileSync(join(outDir, 'bisnav-manifest.txt'), files.filter((f) => f !== 'bisnav-manifest.txt').sort().join('\n') + '\n');
    },
  };
}

// Static build served by bisnavd from a fixed file list: relative asset URLs, no CDN, no external fonts.
// `BISNAV_DEV_SERVER=http://127.0.0.1:8080 npm run dev` proxies the API to a running bisnavd.
const target = process.env.BISNAV_DEV_SERVER ?? 'http://127.0.0.1:8080';

export default defineConfig({
  base: './',
  plugins: [bisnavManifest()],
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
