// Minimal static file server for web/dist (layout preview only; the real UI is served by bisnavd).
import http from 'node:http';
import { readFileSync, existsSync } from 'node:fs';
import path from 'node:path';

const kTypes = { '.html': 'text/html', '.js': 'text/javascript', '.css': 'text/css', '.png': 'image/png', '.svg': 'image/svg+xml' };

export function serveDist(dist) {
  const server = http.createServer((req, res) => {
    const url = new URL(req.url, 'http://x');
    let p = path.normalize(decodeURIComponent(url.pathname)).replace(/^(\.\.[/\\])+/, '');
    if (p === '/' || p === '') p = '/index.html';
    const file = path.join(dist, p);
    if (!file.startsWith(dist) || !existsSync(file)) {
      res.writeHead(404, { 'Content-Type': 'application/json' });
      res.end('{"code":"NOT_FOUND","message":"no such route in the layout preview"}');
      return;
    }
    res.writeHead(200, { 'Content-Type': kTypes[path.extname(file)] ?? 'application/octet-stream' });
    res.end(readFileSync(file));
  });
  return new Promise((resolve) => server.listen(0, '127.0.0.1', () => resolve({ server, url: `http://127.0.0.1:${server.address().port}` })));
}
