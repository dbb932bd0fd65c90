// The bridge's HTTP side under abuse, over raw TCP sockets: path traversal in the static files, methods,
// long URLs, malformed requests and upgrades, slow headers. Each gets a status, never a crash or a hang.
import { describe, expect, it } from 'vitest';
import { connect } from 'node:net';
import { mkdirSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import type { Bridge } from '../../server/bridge.ts';
import { tempDir } from './harness.ts';
import { client, deferrals, inProcessBridge } from './rig.ts';

const defer = deferrals();

interface Reply { status: number; head: string; body: string; ms: number }

/**
 * Writes `chunks` to the bridge's port over one TCP socket, `everyMs` apart (slowly, for a slowloris
 * client), and resolves with what came back once the server closes the socket; rejects if it has not
 * within `ms`: a hang.
 */
function raw(bridge: Bridge, chunks: string[] | string, everyMs = 0, ms = 10_000): Promise<Reply> {
  const list = typeof chunks === 'string' ? [chunks] : chunks;
  return new Promise((resolve, reject) => {
    const s = connect(Number(new URL(bridge.urls.http).port), '127.0.0.1');
    const t0 = Date.now();
    let out = '';
    let next = 0;
    const write = () => { if (next < list.length && !s.destroyed) s.write(list[next++], 'latin1'); };
    const trickle = setInterval(write, everyMs);
    write();
    s.on('data', (d) => { out += d.toString('latin1'); });
    s.on('error', () => undefined); // a reset after the reply; what was read is the answer
    s.on('close', () => {
      clearInterval(trickle);
      clearTimeout(timer);
      const [head, body = ''] = out.split('\r\n\r\n', 2);
      resolve({ status: Number(/^HTTP\/1\.1 (\d{3}) /.exec(head)?.[1] ?? 0), head, body, ms: Date.now() - t0 });
    });
    const timer = setTimeout(() => { clearInterval(trickle); s.destroy(); reject(new Error(`no end of the reply after ${ms} ms; got ${JSON.stringify(out.slice(0, 80))}`)); }, ms);
  });
}

const get = (path: string, method = 'GET', headers = '') => `${method} ${path} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n${headers}\r\n`;
const UPGRADE = 'Connection: Upgrade\r\nUpgrade: websocket\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n';
const upgrade = (path: string, headers = UPGRADE, method = 'GET') => `${method} ${path} HTTP/1.1\r\nHost: 127.0.0.1\r\n${headers}\r\n`;

/** A bridge serving an app directory, with a secret file beside the directory (outside it). */
async function appBridge(): Promise<Bridge> {
  const t = tempDir();
  defer(t.cleanup);
  const app = join(t.dir, 'app');
  mkdirSync(join(app, 'assets'), { recursive: true });
  mkdirSync(join(app, 'empty'));
  writeFileSync(join(app, 'index.html'), '<h1>app</h1>\n');
  writeFileSync(join(app, 'assets', 'a.js'), 'export {};\n');
  writeFileSync(join(t.dir, 'secret.txt'), 'secret\n');
  return inProcessBridge(defer, { appDir: app, headersTimeoutMs: 1000 });
}

describe('the static files', () => {
  it('serve the app, and answer 404 to every way out of its directory: .., encoded dots and slashes, backslashes, NUL, absolute URIs', async () => {
    const bridge = await appBridge();
    expect(await raw(bridge, get('/'))).toMatchObject({ status: 200, body: '<h1>app</h1>\n' });
    expect(await raw(bridge, get('/assets/a.js'))).toMatchObject({ status: 200, head: expect.stringMatching(/content-type: text\/javascript/i) });
    // The secret is one level up: each of these names it from inside the app directory.
    for (const path of ['/../secret.txt', '/../../../../../etc/passwd', '/%2e%2e/secret.txt', '/..%2fsecret.txt', '/%2e%2e%2fsecret.txt',
      '/assets/..%2f..%2fsecret.txt', '/..%5csecret.txt', '/..\\secret.txt', '/index.html%00', '/index.html%00.js', 'http://evil/../secret.txt',
      '/empty/', '/nothing']) {
      const r = await raw(bridge, get(path));
      expect({ path, status: r.status, body: r.body }).toEqual({ path, status: 404, body: 'not found\n' });
    }
    expect(await raw(bridge, get('/%zz'))).toMatchObject({ status: 400, body: 'bad path\n' });
  });

  it('answer HEAD with the headers alone and OPTIONS, POST, PUT and DELETE with 405 and Allow', async () => {
    const bridge = await appBridge();
    const head = await raw(bridge, get('/', 'HEAD'));
    expect(head).toMatchObject({ status: 200, body: '', head: expect.stringMatching(/content-length: 13/i) });
    for (const method of ['OPTIONS', 'POST', 'PUT', 'DELETE', 'PATCH']) {
      const r = await raw(bridge, get('/', method, 'Content-Length: 5\r\n') + 'hello');
      expect({ method, status: r.status, body: r.body }).toEqual({ method, status: 405, body: 'method not allowed: GET or HEAD\n' });
      expect(r.head).toMatch(/\r\nallow: GET, HEAD/i);
    }
    expect(await raw(bridge, get('*', 'OPTIONS'))).toMatchObject({ status: 405 });
  });

  it('answer a 20 KB URL with 431, an 8 KB one normally, and a request that is not HTTP with 400', async () => {
    const bridge = await appBridge();
    expect(await raw(bridge, get(`/${'a'.repeat(20_000)}`))).toMatchObject({ status: 431 });
    expect(await raw(bridge, get(`/${'a'.repeat(8000)}`))).toMatchObject({ status: 404 });
    expect(await raw(bridge, 'HELLO\r\n\r\n')).toMatchObject({ status: 400 });
    expect(await raw(bridge, '\u0000\u0001\u00ff\r\n\r\n')).toMatchObject({ status: 400 });
    expect(await raw(bridge, `GET / HTTP/1.1\r\nHost: x\r\nBad Header\r\n\r\n`)).toMatchObject({ status: 400 });
  });
});

describe('the WebSocket upgrade', () => {
  it('refuses bad upgrades with a status each: no key, a short key, another protocol, another version, POST, another path, a huge query', async () => {
    const bridge = await appBridge();
    const cases: [string, string, number][] = [
      ['no key', upgrade('/ws', UPGRADE.replace(/Sec-WebSocket-Key.*\r\n/, '')), 400],
      ['a short key', upgrade('/ws', UPGRADE.replace('dGhlIHNhbXBsZSBub25jZQ==', 'short')), 400],
      ['h2c', upgrade('/ws', 'Connection: Upgrade\r\nUpgrade: h2c\r\n'), 400],
      ['version 99', upgrade('/ws', UPGRADE.replace('Version: 13', 'Version: 99')), 400],
      ['POST', upgrade('/ws', UPGRADE, 'POST'), 405],
      ['another path', upgrade('/wss'), 404],
      ['a path below', upgrade('/ws/x'), 404],
      ['a huge query', upgrade(`/ws?${'q'.repeat(20_000)}`), 431],
      ['a foreign origin', upgrade('/ws', `${UPGRADE}Origin: http://evil.example\r\n`), 403],
    ];
    for (const [what, text, status] of cases) expect({ what, status: (await raw(bridge, text)).status }).toEqual({ what, status });
    const c = await client(defer, bridge.urls.ws);
    expect(await c.request({ op: 'ping' })).toMatchObject({ op: 'pong' });
  });
});

describe('slow clients', () => {
  it('answer 408 to a request and an upgrade whose headers trickle in a line every 200 ms, after the headers timeout, and serve others meanwhile', async () => {
    const bridge = await appBridge();
    const lines = (first: string) => [first, ...Array.from({ length: 100 }, (_, i) => `X-Slow-${i}: ${i}\r\n`)];
    const slow = [raw(bridge, lines('GET / HTTP/1.1\r\n'), 200, 20_000), raw(bridge, lines('GET /ws HTTP/1.1\r\n' + UPGRADE), 200, 20_000)];
    const c = await client(defer, bridge.urls.ws);
    expect(await c.request({ op: 'ping' })).toMatchObject({ op: 'pong' });
    for (const r of await Promise.all(slow)) {
      expect(r.status).toBe(408);
      // The timeout is 1 s here, checked every second: without it Node waits 60 s, checked every 30 s.
      expect(r.ms).toBeGreaterThanOrEqual(900);
      expect(r.ms).toBeLessThan(10_000);
    }
  }, 30_000);

  it('close 400 slow sockets, more than the bridge takes at once, within the timeout, then take a client again', async () => {
    const bridge = await appBridge();
    const replies = await Promise.all(Array.from({ length: 400 }, () => raw(bridge, ['GET / HTTP/1.1\r\n', 'X-A: 1\r\n', 'X-B: 2\r\n', 'X-C: 3\r\n'], 500, 20_000)));
    // Beyond its 256 sockets the bridge closes a new one at once (status 0: no reply); the others get 408.
    const timedOut = replies.filter((r) => r.status === 408).length;
    expect(timedOut).toBeGreaterThanOrEqual(200);
    expect(timedOut).toBeLessThan(400);
    expect(replies.every((r) => r.status === 408 || (r.status === 0 && r.body === ''))).toBe(true);
    const c = await client(defer, bridge.urls.ws);
    expect(await c.request({ op: 'ping' })).toMatchObject({ op: 'pong' });
  }, 60_000);
});
