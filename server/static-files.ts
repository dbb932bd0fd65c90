/**
 * A small static file handler for the built app (`serve --app DIR`): GET and HEAD only, paths kept
 * inside DIR, `index.html` for directories, a content type by extension, 404 for anything else.
 */
import { createReadStream } from 'node:fs';
import { stat } from 'node:fs/promises';
import type { IncomingMessage, ServerResponse } from 'node:http';
import { extname, join, resolve, sep } from 'node:path';

const TYPES: Record<string, string> = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8', '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8', '.json': 'application/json', '.svg': 'image/svg+xml', '.png': 'image/png',
  '.jpg': 'image/jpeg', '.ico': 'image/x-icon', '.wasm': 'application/wasm', '.txt': 'text/plain; charset=utf-8',
  '.vox': 'application/octet-stream', '.map': 'application/json', '.woff2': 'font/woff2',
};

function plain(res: ServerResponse, status: number, text: string, headers: Record<string, string> = {}): void {
  const body = `${text}\n`;
  res.writeHead(status, { 'content-type': 'text/plain; charset=utf-8', 'content-length': Buffer.byteLength(body), 'x-content-type-options': 'nosniff', ...headers });
  res.end(body);
}

/** Returns a request handler serving the files under `dir`. */
export function staticFiles(dir: string): (req: IncomingMessage, res: ServerResponse) => Promise<void> {
  const root = resolve(dir);
  return async (req, res) => {
    if (req.method !== 'GET' && req.method !== 'HEAD') { plain(res, 405, 'method not allowed: GET or HEAD', { allow: 'GET, HEAD' }); return; }
    let path: string;
    try {
      path = decodeURIComponent(new URL(req.url ?? '/', 'http://x').pathname);
    } catch {
      plain(res, 400, 'bad path'); return;
    }
    let file = resolve(join(root, path));
    if (path.includes('\0') || (file !== root && !file.startsWith(root + sep))) { plain(res, 404, 'not found'); return; }
    try {
      let s = await stat(file);
      if (s.isDirectory()) { file = join(file, 'index.html'); s = await stat(file); }
      if (!s.isFile()) { plain(res, 404, 'not found'); return; }
      res.writeHead(200, {
        'content-type': TYPES[extname(file).toLowerCase()] ?? 'application/octet-stream',
        'content-length': s.size, 'x-content-type-options': 'nosniff',
      });
      if (req.method === 'HEAD') { res.end(); return; }
      createReadStream(file).on('error', () => res.destroy()).pipe(res);
    } catch {
      plain(res, 404, 'not found');
    }
  };
}
