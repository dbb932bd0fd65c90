import { afterEach, describe, expect, it, vi } from 'vitest';
import { BridgeClient, handMovesNote, PING_MS, type HandMoveView, type SocketLike } from '../../src/app/drive/bridge-client.ts';
import { BRIDGE_PROTOCOL, BRIDGE_VERSION } from '../../src/core/protocol/index.ts';

class FakeSocket implements SocketLike {
  readyState = 0;
  sent: any[] = [];
  closed = false;
  onopen: (() => void) | null = null;
  onclose: ((e: { code: number; reason: string }) => void) | null = null;
  onerror: (() => void) | null = null;
  onmessage: ((e: { data: unknown }) => void) | null = null;
  send(text: string) { this.sent.push(JSON.parse(text)); }
  close() { this.closed = true; }
  open() { this.readyState = 1; this.onopen?.(); }
  serve(m: unknown) { this.onmessage?.({ data: typeof m === 'string' ? m : JSON.stringify(m) }); }
}

const hello = {
  op: 'hello', protocol: BRIDGE_PROTOCOL, version: BRIDGE_VERSION, server: 'test', capabilities: [],
  limits: { maxMessageBytes: 1 << 20, maxQueue: 64 }, link: { state: 'open', path: 'virtual:2' },
  robots: [{ robot: 'R1', state: 'READY', seq: 0 }, { robot: 'R2', state: 'READY', seq: 0 }],
};

function connected() {
  const sock = new FakeSocket();
  const c = new BridgeClient(() => sock);
  c.connect('ws://127.0.0.1:1/ws');
  sock.open();
  sock.serve(hello);
  sock.serve({ op: 'ack', id: sock.sent[0].id, stage: 'done' });
  return { c, sock };
}

describe('BridgeClient', () => {
  it('sends hello with the protocol version first and is connected once the server acknowledges it', () => {
    const { c, sock } = connected();
    expect(sock.sent[0]).toMatchObject({ op: 'hello', version: BRIDGE_VERSION });
    expect(c.state).toBe('connected');
    expect([...c.robots.keys()]).toEqual(['R1', 'R2']);
    expect(c.link?.state).toBe('open');
    c.disconnect();
  });

  it('tracks the acknowledgement stages of a request in the log by its id', () => {
    const { c, sock } = connected();
    const id = c.request({ op: 'motion', robot: 'R1', motion: 'step_forward' }, 'R1 step_forward');
    expect(sock.sent.at(-1)).toEqual({ op: 'motion', robot: 'R1', motion: 'step_forward', id });
    for (const stage of ['queued', 'written', 'accepted']) {
      sock.serve({ op: 'ack', id, stage, robot: 'R1' });
      expect(c.log.at(-1)!.stage).toBe(stage);
    }
    sock.serve({ op: 'error', id, code: 'robot_error', message: 'SEAT' });
    expect(c.log.at(-1)).toMatchObject({ stage: 'error', error: 'robot_error: SEAT' });
    c.disconnect();
  });

  it('folds sensor and robot events into the robot table', () => {
    const { c, sock } = connected();
    sock.serve({ op: 'sensor', seq: 1, robot: 'R1', n: 1, sensors: [true, false, true, true] });
    sock.serve({ op: 'sensor', seq: 2, robot: 'R1', n: 2, sensors: [true, true, true, true] });
    sock.serve({ op: 'robot', seq: 1, robot: 'R2', state: 'STOPPED', motion_seq: 7 });
    sock.serve({ op: 'robot', seq: 2, robot: 'R2', state: 'READY' });
    expect(c.robots.get('R1')).toMatchObject({ sensors: [true, true, true, true], sensorFrames: 2 });
    // The robot's own number, not the stream's seq; an older bridge's event without it keeps the last known.
    expect(c.robots.get('R2')).toMatchObject({ state: 'READY', seq: 7 });
    c.disconnect();
  });

  it('records a malformed server frame as a problem and keeps going', () => {
    const { c, sock } = connected();
    sock.serve('{not json');
    sock.serve({ op: 'sensor', seq: 1, robot: 'R1', n: 1, sensors: [true] });
    expect(c.problems).toHaveLength(2);
    expect(c.problems[0]).toMatch(/bad_json/);
    expect(c.state).toBe('connected');
    c.disconnect();
  });

  it('logs a request made while offline as refused instead of sending it', () => {
    const c = new BridgeClient(() => new FakeSocket());
    expect(c.estop()).toBeNull();
    expect(c.log[0]).toMatchObject({ op: 'estop', stage: 'error', error: 'not connected to the bridge' });
  });

  it('says the bridge is not running when the socket closes before opening', () => {
    const sock = new FakeSocket();
    const c = new BridgeClient(() => sock);
    c.connect('ws://127.0.0.1:9/ws');
    sock.onclose?.({ code: 1006, reason: '' });
    expect(c.state).toBe('offline');
    expect(c.reason).toMatch(/^bridge not reachable at ws:\/\/127\.0\.0\.1:9\/ws; design and simulation keep working/);
  });

  it('disconnects with the reason when the server refuses the hello', () => {
    const sock = new FakeSocket();
    const c = new BridgeClient(() => sock);
    c.connect('ws://x/ws');
    sock.open();
    sock.serve({ op: 'error', id: sock.sent[0].id, code: 'version', message: 'this server speaks version 2' });
    expect(c.state).toBe('offline');
    expect(c.reason).toBe('the bridge refused the connection: this server speaks version 2');
    expect(sock.closed).toBe(true);
  });

  describe('when the link goes away', () => {
    afterEach(() => { vi.useRealTimers(); });

    it('reconnects with growing delays after an established connection drops, until disconnect()', () => {
      vi.useFakeTimers();
      const sockets: FakeSocket[] = [];
      const c = new BridgeClient(() => { const s = new FakeSocket(); sockets.push(s); return s; });
      c.connect('ws://x/ws');
      sockets[0].open();
      sockets[0].serve({ op: 'ack', id: sockets[0].sent[0].id, stage: 'done' });
      sockets[0].onclose?.({ code: 1006, reason: '' });
      expect(c.reason).toBe('connection lost (code 1006); reconnecting in 1 s');
      vi.advanceTimersByTime(1000);
      expect(sockets).toHaveLength(2);
      sockets[1].onclose?.({ code: 1006, reason: '' });
      expect(c.reason).toMatch(/reconnecting in 2 s$/);
      c.disconnect();
      vi.advanceTimersByTime(60_000);
      expect(sockets).toHaveLength(2);
      expect(c.state).toBe('offline');
    });

    it('pings on a period and treats a server that stops answering as a lost connection', () => {
      vi.useFakeTimers();
      let now = 0;
      const sockets: FakeSocket[] = [];
      const c = new BridgeClient(() => { const s = new FakeSocket(); sockets.push(s); return s; }, () => now);
      c.connect('ws://x/ws');
      sockets[0].open();
      sockets[0].serve({ op: 'ack', id: sockets[0].sent[0].id, stage: 'done' });
      now += PING_MS; vi.advanceTimersByTime(PING_MS);
      expect(sockets[0].sent.at(-1)).toMatchObject({ op: 'ping' });
      now += 3 * PING_MS; vi.advanceTimersByTime(3 * PING_MS);
      // The silent socket was closed and a new one opened in its place.
      expect(sockets[0].closed).toBe(true);
      expect(sockets).toHaveLength(2);
      expect(c.state).toBe('connecting');
      c.disconnect();
    });

    it('marks requests still waiting when the connection drops as lost, forgets the run and robot states, and asks for the status after reconnecting', () => {
      vi.useFakeTimers();
      const sockets: FakeSocket[] = [];
      const c = new BridgeClient(() => { const s = new FakeSocket(); sockets.push(s); return s; });
      c.connect('ws://x/ws');
      sockets[0].open();
      sockets[0].serve(hello);
      sockets[0].serve({ op: 'ack', id: sockets[0].sent[0].id, stage: 'done' });
      const status = sockets[0].sent.at(-1);
      expect(status).toMatchObject({ op: 'status' });
      const run = c.request({ op: 'run', plan: {} }, 'run simulated plan')!;
      sockets[0].serve({ op: 'ack', id: run, stage: 'queued', run: 'run-1' });
      sockets[0].serve({ op: 'run', seq: 1, run: 'run-1', state: 'running', robots: [{ robot: 'R1', done: 0, total: 3, state: 'running' }] });
      const ping = c.request({ op: 'ping' })!;
      expect(c.run?.state).toBe('running');
      sockets[0].onclose?.({ code: 1006, reason: '' });
      const entry = (id: number | string | null) => c.log.find((e) => e.id === id)!;
      expect(entry(run)).toMatchObject({ stage: 'error', error: expect.stringMatching(/^connection lost before the bridge answered; it may still be running there/) });
      expect(entry(ping)).toMatchObject({ stage: 'error', error: 'connection lost before the bridge answered' });
      expect(c.run).toBeNull();
      expect(c.link).toBeNull();
      expect([...c.robots.values()].map((r) => r.state)).toEqual(['unknown', 'unknown']);
      // The status request is not a log line of its own.
      expect(c.log.some((e) => e.op === 'status')).toBe(false);
      vi.advanceTimersByTime(1000);
      sockets[1].open();
      sockets[1].serve({ op: 'ack', id: sockets[1].sent[0].id, stage: 'done' });
      expect(sockets[1].sent.at(-1)).toMatchObject({ op: 'status' });
      sockets[1].serve({ op: 'status', id: sockets[1].sent.at(-1).id, link: { state: 'open', path: 'virtual:2' }, robots: [{ robot: 'R1', state: 'READY', seq: 0 }], run: null });
      expect(c.link?.state).toBe('open');
      expect(c.robots.get('R1')?.state).toBe('READY');
      c.disconnect();
    });
  });
});

describe('the robot table\'s hand moves', () => {
  const move = (index: number, stage: HandMoveView['stage'], motion = 'SF:d=10000', extra: Partial<HandMoveView> = {}): HandMoveView => ({ index, motion, stage, at: 0, expected_ms: 500, ...extra });

  it('says how many primitives a robot was told by hand since which run, the last and its outcome, counting those the bridge forgot', () => {
    expect(handMovesNote(undefined, null)).toBe('none since the bridge started');
    expect(handMovesNote(undefined, 'run-3')).toBe('none since run-3');
    expect(handMovesNote({ after: 'run-1', dropped: 0, moves: [move(0, 'done'), move(1, 'accepted', 'T9:d=10000')] }, 'run-1')).toBe('2 since run-1: last turn_90 under way');
    expect(handMovesNote({ after: null, dropped: 0, moves: [move(0, 'done')] }, 'run-9')).toBe('1 since the bridge started: last step_forward done');
    expect(handMovesNote({ after: 'run-2', dropped: 3, moves: [move(3, 'failed', 'SF:d=10000', { code: 'seat' })] }, null)).toBe('4 since run-2: last step_forward failed (seat) (3 forgotten by the bridge)');
    expect(handMovesNote({ after: 'run-2', dropped: 0, moves: [move(0, 'done', 'junk')] }, null)).toBe('1 since run-2: last junk done');
  });

  it('follows the hand events as they come and a status reply\'s lists', () => {
    const { c, sock } = connected();
    const row = () => handMovesNote(c.hand.get('R1'), c.run?.robots.some((r) => r.robot === 'R1') ? c.run.run : null);
    expect(row()).toBe('none since the bridge started');
    sock.serve({ op: 'hand', seq: 1, robot: 'R1', after: null, index: 0, motion: 'SF:d=10000', stage: 'accepted', expected_ms: 500 });
    expect(row()).toBe('1 since the bridge started: last step_forward under way');
    sock.serve({ op: 'hand', seq: 2, robot: 'R1', after: null, index: 0, motion: 'SF:d=10000', stage: 'done', expected_ms: 500, sensors: [true, true, true, true] });
    expect(row()).toBe('1 since the bridge started: last step_forward done');
    sock.serve({
      op: 'status', id: 77, link: { state: 'open', path: 'v' }, robots: [{ robot: 'R1', state: 'READY', seq: 7 }],
      run: { run: 'run-1', state: 'done', robots: [{ robot: 'R1', done: 2, total: 2, state: 'done' }] },
      hand: [{ robot: 'R1', after: 'run-1', dropped: 0, moves: [{ index: 0, motion: 'T9:d=10000', stage: 'done', expected_ms: 500, elapsed_ms: 10 }, { index: 1, motion: 'SB:d=10000', stage: 'failed', expected_ms: 500, elapsed_ms: 5, code: 'seat', message: 'x' }] }],
    });
    expect(row()).toBe('2 since run-1: last step_back failed (seat)');
    c.disconnect();
  });
});
