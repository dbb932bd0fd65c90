// Malformed input on both sides, fuzzing, origin and token checks, heartbeats.
import { describe, expect, it } from 'vitest';
import { spawnSync } from 'node:child_process';
import { SerialPort } from 'serialport';
import WebSocket from 'ws';
import type { Bridge, BridgeOptions } from '../../server/bridge.ts';
import { ReadlineParser } from '@serialport/parser-readline';
import { decodeRadio, encodeRadio } from '../../src/core/protocol/radio.ts';
import { mv, startBridge, startSocat, tempDir, until, type TestClient } from './harness.ts';
import { client, deferrals, inProcessBridge } from './rig.ts';

const defer = deferrals();

const virtualBridge = (extra: Partial<BridgeOptions> = {}) => inProcessBridge(defer, extra);

const connect = (url: string, opts: WebSocket.ClientOptions = {}, greet = true) => client(defer, url, opts, greet);

/** Sends a raw frame and waits for the error it must get. */
async function errorFor(c: TestClient, frame: string | Buffer, binary = false): Promise<{ code: string; message: string }> {
  const before = c.messages.length;
  c.ws.send(frame, { binary });
  const m = await until('an error reply', 5000, () => c.messages.slice(before).find((x) => x.op === 'error'));
  if (m.op !== 'error') throw new Error('unreachable');
  return m;
}

describe('malformed client input', () => {
  it('gets one error reply per bad frame and leaves the connection and other clients working', async () => {
    const bridge = await virtualBridge({ maxMessageBytes: 4096 });
    const bad = await connect(bridge.urls.ws);
    const other = await connect(bridge.urls.ws);
    expect(await errorFor(bad, 'not json')).toMatchObject({ code: 'bad_json' });
    expect(await errorFor(bad, '{"op":"teleport","id":1}')).toMatchObject({ code: 'unknown_op' });
    expect(await errorFor(bad, '{"op":"motion","id":2,"robot":"R1","motion":42}')).toMatchObject({ code: 'bad_message', message: expect.stringMatching(/motion/) });
    expect(await errorFor(bad, '{"op":"motion","id":3,"robot":"R1","motion":"step forward"}')).toMatchObject({ code: 'bad_message' });
    expect(await errorFor(bad, '{"op":"motion","id":4,"robot":"R1","motion":"step"}')).toMatchObject({ code: 'bad_message', message: expect.stringMatching(/^motion: .*':'/) });
    expect(await errorFor(bad, '{"op":"run","id":4,"plan":{"format":"nope"}}')).toMatchObject({ code: 'bad_plan' });
    expect(await errorFor(bad, '{"op":"motion","id":5,"robot":"R9","motion":"SF:d=10000"}')).toMatchObject({ code: 'unknown_robot' });
    expect(await errorFor(bad, '{"op":"resume","id":6}')).toMatchObject({ code: 'no_run' });
    expect(await errorFor(bad, Buffer.from([1, 2, 3]), true)).toMatchObject({ code: 'bad_message', message: expect.stringMatching(/binary/) });
    expect(await errorFor(bad, JSON.stringify({ op: 'ping', id: 7, pad: 'x'.repeat(5000) }))).toMatchObject({ code: 'too_large' });
    expect(await bad.request({ op: 'ping' })).toMatchObject({ op: 'pong' });
    expect(await other.request({ op: 'motion', robot: 'R1', motion: mv('step_forward') })).toMatchObject({ op: 'ack', stage: 'done' });
  });

  it('refuses a frame nested 6 000 deep (12 KB), quotes a 60-deep op and a 50 KB key short, and keeps serving: quoting such an op used to throw and kill the bridge', async () => {
    const bridge = await virtualBridge();
    const c = await connect(bridge.urls.ws);
    const deep = (n: number) => '['.repeat(n) + ']'.repeat(n);
    expect(await errorFor(c, `{"op":${deep(6000)},"id":1}`)).toMatchObject({ code: 'bad_message', message: 'frame nested deeper than 64 levels at line 1 column 70' });
    expect(await errorFor(c, `{"op":"run","id":2,"plan":{"format":${deep(6000)}}}`)).toMatchObject({ code: 'bad_message', message: expect.stringMatching(/^frame nested deeper than 64 levels/) });
    expect(await errorFor(c, `{"op":${deep(60)},"id":3}`)).toMatchObject({ code: 'unknown_op', message: expect.stringMatching(/^unknown op \[{37}\.\.\.; expected one of hello /) });
    expect(await errorFor(c, `{"op":"ping","id":4,"${'k'.repeat(50_000)}":1}`)).toMatchObject({ code: 'bad_message', message: `ping: message: unknown field "${'k'.repeat(36)}...` });
    expect(await c.request({ op: 'motion', robot: 'R1', motion: mv('step_forward') })).toMatchObject({ op: 'ack', stage: 'done' });
  });

  it('closes a connection that sends a frame far over the limit (1009), and only that one', async () => {
    const bridge = await virtualBridge({ maxMessageBytes: 1024 });
    const huge = await connect(bridge.urls.ws);
    const other = await connect(bridge.urls.ws);
    const closed = new Promise<number>((r) => huge.ws.once('close', (code) => r(code)));
    huge.ws.send('x'.repeat(10_000));
    expect(await closed).toBe(1009);
    expect(await other.request({ op: 'ping' })).toMatchObject({ op: 'pong' });
  });

  it('requires hello with the protocol version before anything else', async () => {
    const bridge = await virtualBridge();
    const c = await connect(bridge.urls.ws, {}, false);
    expect(await c.request({ op: 'status' })).toMatchObject({ op: 'error', code: 'hello_required' });
    const closed = new Promise<number>((r) => c.ws.once('close', (code) => r(code)));
    expect(await c.request({ op: 'hello', version: 99 })).toMatchObject({ op: 'error', code: 'version' });
    expect(await closed).toBe(4000);
  });

  it('refuses a large frame before hello unread, with hello_required, and still takes the hello after it', async () => {
    const bridge = await virtualBridge();
    const c = await connect(bridge.urls.ws, {}, false);
    c.ws.send(JSON.stringify({ op: 'status', id: 'big', pad: 'x'.repeat(100_000) }));
    expect(await c.waitFor('the refusal', (m) => m.op === 'error')).toEqual({ op: 'error', id: null, code: 'hello_required', message: 'send hello with the protocol version first' });
    expect(await c.request({ op: 'hello', version: 1 })).toMatchObject({ op: 'ack', stage: 'done' });
    expect(await c.request({ op: 'status' })).toMatchObject({ op: 'status' });
  });

  it('survives thousands of random frames while another client keeps working', async () => {
    // No rate limit: this is about reading frames; the limit would close the fuzzer after 400 (limits.test.ts).
    const bridge = await virtualBridge({ maxMessageBytes: 2048, rateLimit: null });
    const fuzz = await connect(bridge.urls.ws);
    const other = await connect(bridge.urls.ws);
    let state = 12345;
    const rand = (n: number) => { state = (Math.imul(state, 1103515245) + 12345) >>> 0; return state % n; };
    const ops = ['hello', 'ping', 'status', 'motion', 'run', 'pause', 'resume', 'release', 'bogus', '', 7, null];
    const values = [0, -1, 1.5, 'R1', 'step', '', null, true, [], {}, 'x'.repeat(3000), { format: 'latticework/plan' }, 1e308];
    const frames = 3000;
    for (let i = 0; i < frames; i++) {
      const kind = rand(4);
      let frame: string;
      if (kind === 0) frame = Array.from({ length: rand(60) }, () => String.fromCharCode(rand(256))).join('');
      else if (kind === 1) frame = JSON.stringify(values[rand(values.length)]);
      else {
        const msg: Record<string, unknown> = { op: ops[rand(ops.length)], id: rand(3) ? `f${i}` : values[rand(values.length)] };
        for (const key of ['robot', 'motion', 'plan', 'version', 'start', 'retries', 'zz'].filter(() => rand(2))) msg[key] = values[rand(values.length)];
        frame = kind === 2 ? JSON.stringify(msg) : JSON.stringify(msg).slice(0, rand(40));
      }
      fuzz.ws.send(frame);
    }
    expect(await fuzz.request({ op: 'ping' }, 20_000)).toMatchObject({ op: 'pong' });
    // Every frame got at least one reply (an error, or the ack/pong of a request that happened to be valid).
    expect(fuzz.messages.filter((m) => m.op === 'error' || m.op === 'ack' || m.op === 'pong' || m.op === 'status').length).toBeGreaterThanOrEqual(frames);
    expect(fuzz.invalid).toEqual([]);
    expect(await other.request({ op: 'motion', robot: 'R2', motion: mv('step_forward') })).toMatchObject({ op: 'ack', stage: 'done' });
  }, 30_000);

  it('disconnects a client that floods requests without reading the replies, instead of buffering them without bound', async () => {
    // No rate limit, which would close it first: this is the backstop for a client that stays within one.
    const bridge = await virtualBridge({ maxUnsentBytes: 256 << 10, rateLimit: null });
    const flood = await connect(bridge.urls.ws);
    const other = await connect(bridge.urls.ws);
    // The client stops reading; its kernel buffers fill, then the server's unsent replies grow.
    (flood.ws as unknown as { _socket: { pause(): void; resume(): void } })._socket.pause();
    const closed = new Promise<void>((r) => flood.ws.once('close', () => r()));
    for (let round = 0; round < 40 && flood.ws.readyState === WebSocket.OPEN; round++) {
      for (let i = 0; i < 1000; i++) flood.ws.send(JSON.stringify({ op: 'status', id: `s${round}.${i}` }));
      await new Promise((r) => setTimeout(r, 10));
    }
    (flood.ws as unknown as { _socket: { resume(): void } })._socket.resume();
    await closed;
    expect(await other.request({ op: 'status' })).toMatchObject({ op: 'status' });
  }, 30_000);
});

/** The HTTP status with which the server refuses a WebSocket upgrade. */
function refusal(url: string, opts: WebSocket.ClientOptions): Promise<number> {
  const ws = new WebSocket(url, opts);
  ws.on('error', () => undefined); // terminate() below reports the aborted handshake as an error
  return new Promise<number>((r) => ws.once('unexpected-response', (_req, res) => { r(res.statusCode ?? 0); ws.terminate(); }));
}

describe('connection safety', () => {
  it('refuses a foreign Origin and accepts same-origin and localhost dev origins', async () => {
    const bridge = await virtualBridge();
    expect(await refusal(bridge.urls.ws, { origin: 'http://evil.example' })).toBe(403);
    expect(await refusal(bridge.urls.ws.replace('/ws', '/other'), {})).toBe(404);
    await connect(bridge.urls.ws, { origin: 'http://localhost:5173' });
    await connect(bridge.urls.ws, { origin: bridge.urls.http.replace(/\/$/, '') });
  });

  it('asks clients that do not connect from 127.0.0.1 for the token', async () => {
    const bridge = await virtualBridge({ token: 's3cret' });
    // 127.0.0.2 is still this machine, but not the loopback address the bridge trusts.
    expect(await refusal(bridge.urls.ws, { localAddress: '127.0.0.2' })).toBe(401);
    expect(await refusal(`${bridge.urls.ws}?token=guess`, { localAddress: '127.0.0.2' })).toBe(401);
    const ok = await connect(`${bridge.urls.ws}?token=s3cret`, { localAddress: '127.0.0.2' });
    expect(await ok.request({ op: 'ping' })).toMatchObject({ op: 'pong' });
  });

  it('drops a client that stops answering heartbeats', async () => {
    const bridge = await virtualBridge({ heartbeatMs: 250 });
    const dead = await connect(bridge.urls.ws, { autoPong: false });
    const alive = await connect(bridge.urls.ws);
    const code = await new Promise<number>((r) => dead.ws.once('close', (c) => r(c)));
    expect(code).toBe(1006);
    expect(await alive.request({ op: 'ping' })).toMatchObject({ op: 'pong' });
  });
});

describe('a slow client', () => {
  it('misses telemetry but no reply, and stalls neither the radio nor other clients', async () => {
    const bridge = await virtualBridge({ telemetryHighWaterBytes: 64 << 10 });
    const slow = await connect(bridge.urls.ws);
    const fast = await connect(bridge.urls.ws);
    const socket = (slow.ws as unknown as { _socket: { pause(): void; resume(): void } })._socket;
    socket.pause();
    const slowMotion = slow.post({ op: 'motion', robot: 'R2', motion: mv('grip', { foot: 'front' }) });
    // Telemetry as fast as the bridge can send it: 12 MB of link-status events with long messages
    // (more than the kernel buffers on loopback), in bursts so that the fast client reads in between.
    const frames = 1200;
    const note = 'n'.repeat(10_000);
    for (let burst = 0; burst < frames / 20; burst++) {
      for (let k = 0; k < 20; k++) bridge.radio.emit('link', { state: 'open', path: 'flood', message: note });
      await new Promise((r) => setImmediate(r));
    }
    expect(await fast.request({ op: 'motion', robot: 'R1', motion: mv('grip', { foot: 'front' }) })).toMatchObject({ op: 'ack', stage: 'done' });
    socket.resume();
    expect(await slow.waitFor('its motion done', (m) => 'id' in m && m.id === slowMotion && m.op === 'ack' && m.stage === 'done')).toBeTruthy();
    const seqs = (c: TestClient) => c.messages.flatMap((m) => (m.op === 'link' && m.path === 'flood' ? [m.seq] : []));
    await until('every event at the fast client', 10_000, () => seqs(fast).length === frames);
    // Once it has caught up the slow client gets telemetry again, and the gap shows in seq.
    await until('telemetry again', 10_000, () => {
      bridge.radio.emit('link', { state: 'open', path: 'flood', message: 'last' });
      return seqs(slow).some((q) => q > frames);
    });
    const got = seqs(slow);
    expect(got.length).toBeLessThan(frames);
    expect(got.some((q, i) => i > 0 && q !== got[i - 1] + 1)).toBe(true);
  }, 30_000);
});

/** A bridge on a PTY whose far end the test drives by hand, like a firmware author with a terminal. */
async function handDriven(): Promise<{ far: SerialPort; bridge: Bridge; c: TestClient }> {
  const t = tempDir();
  defer(t.cleanup);
  const socat = await startSocat(t.dir);
  defer(() => socat.stop());
  const far = new SerialPort({ path: socat.robot, baudRate: 115200 });
  await new Promise<void>((r) => far.once('open', () => r()));
  defer(() => new Promise<void>((r) => far.close(() => r())));
  const bridge = await startBridge(socat.host);
  defer(() => bridge.close());
  return { far, bridge, c: await connect(bridge.urls.ws) };
}

describe('the radio side', () => {
  it('joins a line that arrives a few bytes at a time, after a partial line of noise, into one packet', async () => {
    const { far, c } = await handDriven();
    const hello = encodeRadio({ t: 'H', robot: 'R5', version: 1, state: 'READY', last: 0 });
    const text = `noise without end${'#'.repeat(100)}\n${hello}\n`;
    for (let i = 0; i < text.length; i += 7) {
      far.write(text.slice(i, i + 7));
      await new Promise<void>((r) => far.drain(() => setTimeout(r, 2)));
    }
    await c.waitFor('R5 introduced', (m) => m.op === 'robot' && m.robot === 'R5');
    const radio = c.messages.filter((m) => m.op === 'radio');
    expect(radio).toHaveLength(1);
    expect(radio[0]).toMatchObject({ line: expect.stringMatching(/^noise without end#+$/) });
  });

  it('gives up on a robot that stops answering after a bounded number of identical retransmissions', async () => {
    const { far, c } = await handDriven();
    const heard: string[] = [];
    far.pipe(new ReadlineParser({ delimiter: '\n' })).on('data', (line: string) => { if (line.startsWith('$M')) heard.push(line); });
    far.write(`${encodeRadio({ t: 'H', robot: 'R8', version: 1, state: 'READY', last: 41 })}\n`);
    await c.waitFor('R8 introduced', (m) => m.op === 'robot' && m.robot === 'R8');
    expect(await c.request({ op: 'motion', robot: 'R8', motion: mv('step_forward') })).toMatchObject({ op: 'error', code: 'no_reply', message: expect.stringMatching(/20 retransmissions/) });
    // Numbered above the robot's last, sent once and retransmitted 20 times (the tests' setting),
    // unchanged, then no more. (The last copies may still be in the PTY when the reply arrives.)
    await until('21 copies', 5000, () => heard.length >= 21);
    await new Promise((r) => setTimeout(r, 150));
    expect(heard).toEqual(Array(21).fill(encodeRadio({ t: 'M', robot: 'R8', seq: 42, motion: mv('step_forward') })));
  });

  it('repeats the emergency stop to a robot that did not hear it', async () => {
    const { far, c } = await handDriven();
    const heard: string[] = [];
    const hello = (state: 'READY' | 'STOPPED') => `${encodeRadio({ t: 'H', robot: 'R9', version: 1, state, last: 0 })}\n`;
    // This robot misses every broadcast stop but answers queries truthfully, and obeys a stop addressed to it.
    far.pipe(new ReadlineParser({ delimiter: '\n' })).on('data', (line: string) => {
      heard.push(line);
      const d = decodeRadio(line);
      if (d.ok && d.packet.t === 'Q') far.write(hello(heard.includes(encodeRadio({ t: 'X', robot: 'R9' })) ? 'STOPPED' : 'READY'));
    });
    far.write(hello('READY'));
    await c.waitFor('R9 introduced', (m) => m.op === 'robot' && m.robot === 'R9');
    await new Promise((r) => setTimeout(r, 200)); // past the queries that follow the link opening
    expect(await c.request({ op: 'estop' })).toMatchObject({ op: 'ack', stage: 'done' });
    await until('an X addressed to R9', 3000, () => heard.includes(encodeRadio({ t: 'X', robot: 'R9' })));
    expect(heard.filter((l) => l === encodeRadio({ t: 'X', robot: '_' }))).toHaveLength(3);
  });

  it('reports garbage, bad checksums, over-long lines and robots of another protocol version to clients and keeps serving', async () => {
    const { far, c } = await handDriven();
    const good = encodeRadio({ t: 'H', robot: 'R7', version: 1, state: 'READY', last: 0 });
    far.write(`hello robot\n$A R1 7*00\n${'z'.repeat(5000)}\n${'y'.repeat(2000)}`);
    far.write(`\n\u00ff\u0000\n${encodeRadio({ t: 'H', robot: 'R6', version: 2, state: 'READY', last: 0 })}\n${good}\n`);
    await c.waitFor('the good hello', (m) => m.op === 'robot' && m.robot === 'R7');
    const errors = c.messages.filter((m) => m.op === 'radio').map((m) => (m.op === 'radio' ? m.error : ''));
    expect(errors).toEqual(expect.arrayContaining([
      expect.stringMatching(/not a/), expect.stringMatching(/bad checksum/), expect.stringMatching(/longer/), expect.stringMatching(/R6 speaks radio protocol 2/),
    ]));
    expect(await c.request({ op: 'motion', robot: 'R6', motion: mv('step_forward') })).toMatchObject({ op: 'error', code: 'unknown_robot' });
    expect(await c.request({ op: 'ping' })).toMatchObject({ op: 'pong' });
    // A firmware that reports done with the placed foot not seated is caught by the bridge.
    const parser = far.pipe(new ReadlineParser({ delimiter: '\n' }));
    parser.on('data', (line: string) => {
      const d = decodeRadio(line);
      if (d.ok && d.packet.t === 'M') far.write(`${encodeRadio({ t: 'D', robot: 'R7', seq: d.packet.seq, foot: 'B', sensors: [true, false, true, true] })}\n`);
    });
    expect(await c.request({ op: 'motion', robot: 'R7', motion: mv('step_forward') })).toMatchObject({ op: 'error', code: 'seat', message: expect.stringMatching(/not seated/) });
  });
});

describe('the radio side at speed', () => {
  it('counts every one of 5 000 garbage lines among 500 good sensor frames written at once, reports at most 20 a second, and delivers every good frame and a motion', async () => {
    const { far, bridge, c } = await handDriven();
    far.pipe(new ReadlineParser({ delimiter: '\n' })).on('data', (line: string) => {
      const d = decodeRadio(line);
      if (d.ok && d.packet.t === 'M') {
        const seq = d.packet.seq;
        far.write(`${encodeRadio({ t: 'A', robot: 'R5', seq })}\n${encodeRadio({ t: 'D', robot: 'R5', seq, foot: 'B', sensors: [true, true, true, true] })}\n`);
      }
    });
    far.write(`${encodeRadio({ t: 'H', robot: 'R5', version: 1, state: 'READY', last: 0 })}\n`);
    await c.waitFor('R5 introduced', (m) => m.op === 'robot' && m.robot === 'R5');
    let state = 99;
    const rand = (n: number) => { state = (Math.imul(state, 1103515245) + 12345) >>> 0; return state % n; };
    // Random bytes but newlines, a packet with a wrong checksum, a packet cut short, a $ and nothing else.
    const junk = () => {
      const kind = rand(4);
      if (kind === 0) return Buffer.from(Array.from({ length: 1 + rand(200) }, () => { const b = rand(255) + 1; return b === 10 ? 11 : b; }));
      if (kind === 1) return Buffer.from(`${encodeRadio({ t: 'S', robot: 'R5', n: 1e6, sensors: [false, false, false, false] }).slice(0, -2)}00`);
      if (kind === 2) return Buffer.from(encodeRadio({ t: 'S', robot: 'R5', n: 1e6, sensors: [true, true, true, true] }).slice(0, 5 + rand(10)));
      return Buffer.from('$');
    };
    const parts: Buffer[] = [];
    for (let n = 1; n <= 500; n++) {
      for (let k = 0; k < 10; k++) parts.push(junk(), Buffer.from('\n'));
      parts.push(Buffer.from(`${encodeRadio({ t: 'S', robot: 'R5', n, sensors: [n % 2 === 0, true, false, true] })}\n`));
    }
    const t0 = Date.now();
    far.write(Buffer.concat(parts));
    const motion = c.request({ op: 'motion', robot: 'R5', motion: mv('step_forward') });
    await until('5 000 garbage lines counted', 20_000, () => bridge.radio.garbage >= 5000);
    expect(bridge.radio.garbage).toBe(5000);
    await c.waitFor('the last good frame', (m) => m.op === 'sensor' && m.robot === 'R5' && m.n === 500);
    const frames = c.messages.flatMap((m) => (m.op === 'sensor' && m.robot === 'R5' ? [m.n] : []));
    expect(frames).toEqual(Array.from({ length: 500 }, (_, i) => i + 1));
    expect(await motion).toMatchObject({ op: 'ack', stage: 'done' });
    const seconds = (Date.now() - t0) / 1000;
    const reported = c.messages.filter((m) => m.op === 'radio');
    expect(reported.length).toBeGreaterThan(0);
    expect(reported.length).toBeLessThanOrEqual(20 * (Math.ceil(seconds) + 1));
    expect(reported.at(-1)).toMatchObject({ op: 'radio', total: expect.any(Number) });
    expect(await c.request({ op: 'status' })).toMatchObject({ op: 'status', garbage: 5000 });
  }, 40_000);

  it('drops a 1 MB line without a newline, counts it, and reads the good line after it', async () => {
    const { far, bridge, c } = await handDriven();
    far.write(Buffer.alloc(1 << 20, 'x'));
    far.write(`\n${encodeRadio({ t: 'H', robot: 'R4', version: 1, state: 'READY', last: 0 })}\n`);
    await c.waitFor('R4 introduced', (m) => m.op === 'robot' && m.robot === 'R4', 20_000);
    expect(bridge.radio.garbage).toBeGreaterThanOrEqual(1);
    expect(c.messages.filter((m) => m.op === 'radio').map((m) => m.op === 'radio' && m.line)).toContain('<overlong line dropped>');
    expect(await c.request({ op: 'ping' })).toMatchObject({ op: 'pong' });
  }, 40_000);
});

describe('the virtual robot command line', () => {
  it('refuses a robot count, baud rate or seed that is not a whole number with one line and exit 2', () => {
    for (const [flag, value] of [['--robots', '2.5'], ['--baud', '9600.5'], ['--seed', '1e-3'], ['--robots', '0']]) {
      const r = spawnSync(process.execPath, ['--import', 'tsx', 'server/virtual-robot-cli.ts', '--serial', '/dev/null', flag, value], { encoding: 'utf8', timeout: 30_000 });
      expect(r.status).toBe(2);
      expect(r.stderr.trim()).toBe(`virtual-robot: ${flag} must be a whole number from ${flag === '--robots' ? '1 to 99' : flag === '--baud' ? '50 to 4000000' : '0 to 4294967295'}, not "${value}"`);
    }
  }, 60_000);
});
