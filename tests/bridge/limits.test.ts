// The bridge's limits against a hostile or careless client: frame and byte rates, connections.
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import WebSocket from 'ws';
import { MAX_CONNECTIONS } from '../../server/bridge.ts';
import { RATE_LIMITS, RateLimiter } from '../../server/rate-limit.ts';
import { mv, type TestClient } from './harness.ts';
import { client, deferrals, inProcessBridge } from './rig.ts';

const defer = deferrals();

/** Resolves with the close code and reason a client's connection ends with. */
const closed = (c: TestClient) => new Promise<{ code: number; reason: string }>((r) => c.ws.once('close', (code, reason) => r({ code, reason: reason.toString() })));

/** The HTTP status and body with which the server refuses a WebSocket upgrade. */
function refusal(url: string): Promise<{ status: number; body: string }> {
  const ws = new WebSocket(url);
  ws.on('error', () => undefined); // terminate() below reports the aborted handshake as an error
  return new Promise((r) => ws.once('unexpected-response', (_req, res) => {
    let body = '';
    res.on('data', (d: Buffer) => { body += d.toString(); });
    res.on('end', () => { r({ status: res.statusCode ?? 0, body }); ws.terminate(); });
  }));
}

describe('the rate limiter', () => {
  it('passes at most its burst plus its rate times the time since the start, of frames and of bytes, for any arrival times and sizes', () => {
    const l = { framesPerS: 200, framesBurst: 400, bytesPerS: 4000, bytesBurst: 16_000 };
    fc.assert(fc.property(fc.array(fc.tuple(fc.double({ min: 0, max: 20, noNaN: true }), fc.nat(3000)), { maxLength: 2000 }), (arrivals) => {
      const r = new RateLimiter(l, 0);
      let t = 0, frames = 0, bytes = 0;
      for (const [dt, length] of arrivals) {
        t += dt;
        if (r.take(length, t) !== null) continue;
        frames++;
        bytes += length;
        if (frames > l.framesBurst + (l.framesPerS * t) / 1000 + 1e-6 || bytes > l.bytesBurst + (l.bytesPerS * t) / 1000 + 1e-6) return false;
      }
      return true;
    }), { numRuns: 300, seed: 47 });
  });

  it('never refuses a client that keeps to its rate, however long it goes on', () => {
    const r = new RateLimiter(RATE_LIMITS, 0);
    const every = 1000 / RATE_LIMITS.framesPerS;
    for (let i = 1; i <= 100_000; i++) expect(r.take(RATE_LIMITS.bytesPerS / RATE_LIMITS.framesPerS, i * every)).toBeNull();
    // Its burst is still whole at the next frame's time: 400 at once then, and the 401st is refused.
    for (let i = 0; i < RATE_LIMITS.framesBurst; i++) expect(r.take(10, 100_001 * every)).toBeNull();
    expect(r.take(10, 100_001 * every)).toBe('more than 200 frames a second (400 back to back)');
  });
});

describe('the rate limit', () => {
  it('answers a client that sends more frames at once than its burst with one rate_limited error naming the limit, closes it with 1008, and serves another client meanwhile', async () => {
    const bridge = await inProcessBridge(defer);
    const flood = await client(defer, bridge.urls.ws);
    const other = await client(defer, bridge.urls.ws);
    const end = closed(flood);
    for (let i = 0; i < 3 * RATE_LIMITS.framesBurst; i++) flood.ws.send(JSON.stringify({ op: 'ping', id: i }));
    const { code, reason } = await end;
    expect(code).toBe(1008);
    expect(reason).toBe('rate limit: more than 200 frames a second (400 back to back)');
    const errors = flood.messages.filter((m) => m.op === 'error');
    expect(errors).toEqual([{ op: 'error', id: null, code: 'rate_limited', message: 'more than 200 frames a second (400 back to back): the connection is closed' }]);
    // Everything up to the limit was answered (the hello took one frame), nothing after it.
    const pongs = flood.messages.filter((m) => m.op === 'pong').length;
    expect(pongs).toBeGreaterThanOrEqual(RATE_LIMITS.framesBurst - 1);
    expect(pongs).toBeLessThan(2 * RATE_LIMITS.framesBurst);
    expect(await other.request({ op: 'motion', robot: 'R1', motion: mv('step_forward') })).toMatchObject({ op: 'ack', stage: 'done' });
  });

  it('counts WebSocket pings, which ws answers itself, against the limit like frames, for a client that reads its pongs', async () => {
    const bridge = await inProcessBridge(defer);
    const flood = await client(defer, bridge.urls.ws);
    const other = await client(defer, bridge.urls.ws);
    const end = closed(flood);
    // In batches whose pongs are written before the next: ws ends a client with too many pongs unwritten
    // itself (maxPendingAutoPongs), but one that reads its pongs it answers without end.
    for (let i = 0; i < 60 && flood.ws.readyState === WebSocket.OPEN; i++) {
      for (let k = 0; k < 20; k++) flood.ws.ping();
      await new Promise((r) => setTimeout(r, 10));
    }
    expect(await end).toEqual({ code: 1008, reason: 'rate limit: more than 200 frames a second (400 back to back)' });
    expect(flood.messages.filter((m) => m.op === 'error')).toMatchObject([{ code: 'rate_limited' }]);
    expect(await other.request({ op: 'ping' })).toMatchObject({ op: 'pong' });
  });

  it('lets a client send its burst, then more at the sustained rate, without an error', async () => {
    const bridge = await inProcessBridge(defer);
    const c = await client(defer, bridge.urls.ws);
    for (let i = 1; i < RATE_LIMITS.framesBurst; i++) c.post({ op: 'ping' });
    // The bucket refills 200 a second: half a second's worth after a second (longer on a loaded machine).
    await new Promise((r) => setTimeout(r, 1000));
    for (let i = 0; i < RATE_LIMITS.framesPerS / 2; i++) c.post({ op: 'ping' });
    expect(await c.request({ op: 'status' })).toMatchObject({ op: 'status' });
    expect(c.messages.filter((m) => m.op === 'pong')).toHaveLength(RATE_LIMITS.framesBurst - 1 + RATE_LIMITS.framesPerS / 2);
    expect(c.messages.filter((m) => m.op === 'error')).toEqual([]);
    expect(c.ws.readyState).toBe(WebSocket.OPEN);
  });

  it('closes a client that sends more bytes than its byte burst, naming that limit', async () => {
    const bridge = await inProcessBridge(defer, { rateLimit: { ...RATE_LIMITS, bytesPerS: 1000, bytesBurst: 4000 } });
    const c = await client(defer, bridge.urls.ws);
    const end = closed(c);
    const frame = JSON.stringify({ op: 'ping', id: 'p', pad: 'x'.repeat(1200) });
    for (let i = 0; i < 5; i++) c.ws.send(frame);
    expect(await end).toEqual({ code: 1008, reason: 'rate limit: more than 1000 bytes a second (4000 bytes back to back)' });
    expect(c.messages.filter((m) => m.op === 'error').map((m) => m.op === 'error' && m.code)).toEqual(['bad_message', 'bad_message', 'bad_message', 'rate_limited']);
  });

  it('ends the socket of a flooder that does not answer the close frame within a second, freeing its connection', async () => {
    const bridge = await inProcessBridge(defer, { maxConnections: 1 });
    const flood = await client(defer, bridge.urls.ws);
    const socket = (flood.ws as unknown as { _socket: { pause(): void } })._socket;
    for (let i = 0; i < 2 * RATE_LIMITS.framesBurst; i++) flood.ws.send(JSON.stringify({ op: 'ping', id: i }));
    // It stops reading, so it never sees the close frame nor answers it.
    socket.pause();
    const paused = Date.now();
    expect(await refusal(bridge.urls.ws)).toMatchObject({ status: 503 });
    // Without the bridge's own timer ws would wait 30 s for the answer to its close frame.
    while (!(await tryConnect(bridge.urls.ws))) {
      expect(Date.now() - paused).toBeLessThan(15_000);
      await new Promise((r) => setTimeout(r, 100));
    }
  }, 30_000);
});

/** True when a WebSocket connection to `url` opens (then closed again). */
function tryConnect(url: string): Promise<boolean> {
  return new Promise((r) => {
    const ws = new WebSocket(url);
    ws.on('error', () => r(false));
    ws.once('unexpected-response', () => { ws.terminate(); r(false); });
    ws.once('open', () => { ws.close(); r(true); });
  });
}

describe('the connection limit', () => {
  it(`refuses connection ${MAX_CONNECTIONS + 1} at the upgrade with 503 and the reason, and takes one again once a client leaves`, async () => {
    const bridge = await inProcessBridge(defer);
    const clients: TestClient[] = [];
    for (let i = 0; i < MAX_CONNECTIONS; i++) clients.push(await client(defer, bridge.urls.ws, {}, false));
    expect(await refusal(bridge.urls.ws)).toEqual({ status: 503, body: `too many connections: this bridge serves at most ${MAX_CONNECTIONS} at once\n` });
    expect(await clients[0].request({ op: 'hello', version: 1 })).toMatchObject({ op: 'ack', stage: 'done' });
    const gone = closed(clients[5]);
    clients[5].close();
    await gone;
    const again = await client(defer, bridge.urls.ws);
    expect(await again.request({ op: 'ping' })).toMatchObject({ op: 'pong' });
  });
});
