// Real parts for the bridge tests: a socat PTY pair, the standalone virtual robot process, an
// in-process bridge on the real serial path, and `ws` clients that record what they receive.
import { shapeFromSpec } from '../../src/core/lattice/shapes.ts';
import { planMulti } from '../../src/core/plan/multi/plan.ts';
import { planDocOf, type PlanDoc } from '../../src/core/plan/planfile.ts';
import { verifyPlan } from '../../src/core/plan/verify.ts';
import { encodeMotion, type Motion } from '../../src/core/robot/motion-string.ts';
import type { MotionType } from '../../src/core/robot/primitives.ts';
import { spawn, type ChildProcess } from 'node:child_process';
import { closeSync, existsSync, mkdtempSync, openSync, readFileSync, rmSync, writeSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import WebSocket from 'ws';
import { parseServerMessage, type ServerMessage } from '../../src/core/protocol/messages.ts';
import { Bridge, type BridgeOptions } from '../../server/bridge.ts';
import { SerialLink } from '../../server/link.ts';
import { defaultMotionModel } from '../../server/motion-model.ts';
import type { ExecutedMotion } from '../../server/virtual-robot.ts';

/** Virtual and host time scale of the tests: a 10 s primitive takes 5 ms. */
export const TIME_SCALE = 0.0005;

async function until<T>(what: string, ms: number, probe: () => T | undefined | false): Promise<T> {
  const end = Date.now() + ms;
  for (;;) {
    const v = probe();
    if (v) return v;
    if (Date.now() > end) throw new Error(`timed out after ${ms} ms waiting for ${what}`);
    await new Promise((r) => setTimeout(r, 10));
  }
}

/** A temporary directory removed by `cleanup`. */
export function tempDir(): { dir: string; cleanup: () => void } {
  const dir = mkdtempSync(join(tmpdir(), 'lw-bridge-'));
  return { dir, cleanup: () => rmSync(dir, { recursive: true, force: true }) };
}

/** A socat PTY pair with stable symlinks `host` and `robot` in `dir`; `ptys` are the /dev/pts paths. */
export interface Socat { host: string; robot: string; ptys: string[]; stop(): Promise<void> }

export async function startSocat(dir: string): Promise<Socat> {
  const host = join(dir, 'host');
  const robot = join(dir, 'robot');
  const proc = spawn('socat', ['-d', '-d', `pty,raw,echo=0,link=${host}`, `pty,raw,echo=0,link=${robot}`], { stdio: ['ignore', 'ignore', 'pipe'] });
  let err = '';
  proc.stderr!.on('data', (d: Buffer) => { err += d.toString(); });
  const ptys = await until('socat to open two PTYs', 5000, () => {
    const found = [...err.matchAll(/PTY is (\/dev\/pts\/\d+)/g)].map((m) => m[1]);
    return found.length === 2 && existsSync(host) && existsSync(robot) && /starting data transfer/.test(err) ? found : undefined;
  });
  return {
    host, robot, ptys,
    stop: () => new Promise<void>((resolve) => {
      if (proc.exitCode !== null) { resolve(); return; }
      proc.once('exit', () => resolve());
      proc.kill('SIGTERM');
    }),
  };
}

/** The standalone virtual robot process on `path`; `log` is its JSON-lines record of executed motions. */
export interface RobotProcess { log: string; executed(): ExecutedMotion[]; stop(): Promise<void>; stderr(): string }

export async function startRobots(path: string, dir: string, args: string[]): Promise<RobotProcess> {
  const log = join(dir, `executed-${Date.now()}-${Math.random().toString(36).slice(2)}.jsonl`);
  const proc: ChildProcess = spawn(process.execPath, ['--import', 'tsx', 'server/virtual-robot-cli.ts', '--serial', path, '--log', log, '--time-scale', String(TIME_SCALE), ...args], { stdio: ['ignore', 'pipe', 'pipe'] });
  let out = '';
  let err = '';
  proc.stdout!.on('data', (d: Buffer) => { out += d.toString(); });
  proc.stderr!.on('data', (d: Buffer) => { err += d.toString(); });
  await until('the virtual robot to be ready', 15_000, () => {
    if (proc.exitCode !== null) throw new Error(`virtual robot exited: ${err}`);
    return out.includes('ready');
  });
  return {
    log,
    executed: () => (existsSync(log) ? readFileSync(log, 'utf8').trim().split('\n').filter(Boolean).map((l) => JSON.parse(l) as ExecutedMotion) : []),
    stderr: () => err,
    stop: () => new Promise<void>((resolve) => {
      if (proc.exitCode !== null) { resolve(); return; }
      proc.once('exit', () => resolve());
      proc.kill('SIGTERM');
    }),
  };
}

/** A bridge in this process on the serial path `path`, with test timing. */
export async function startBridge(path: string, extra: Partial<BridgeOptions> = {}): Promise<Bridge> {
  const bridge = new Bridge({
    link: new SerialLink({ path, backoffMs: 20, maxBackoffMs: 200 }),
    // Quick retransmission keeps the lossy tests fast; many retries keep a loaded machine (the robot
    // is another process) from being mistaken for a silent robot.
    radio: { ackTimeoutMs: 40, maxRetries: 20, expectedMs: (m) => defaultMotionModel.durationS(m) * 1000 * TIME_SCALE },
    ...extra,
  });
  await bridge.start();
  return bridge;
}

/** A WebSocket client that greets the server and records every message. */
export class TestClient {
  readonly messages: ServerMessage[] = [];
  readonly invalid: string[] = [];
  private nextId = 1;
  private waiters = new Set<(m: ServerMessage) => void>();
  private constructor(readonly ws: WebSocket) {
    ws.on('message', (d) => {
      const p = parseServerMessage(d.toString());
      if (!p.ok) { this.invalid.push(p.message); return; }
      this.messages.push(p.msg);
      for (const w of this.waiters) w(p.msg);
    });
  }

  static async connect(url: string, opts: WebSocket.ClientOptions = {}, greet = true): Promise<TestClient> {
    const ws = new WebSocket(url, opts);
    // Listen before `open`: the server's hello can arrive in the same chunk as the upgrade response.
    const c = new TestClient(ws);
    await new Promise<void>((resolve, reject) => { ws.once('open', () => resolve()); ws.once('error', reject); });
    await c.waitFor('hello', (m) => m.op === 'hello');
    if (greet) await c.request({ op: 'hello', version: 1 });
    return c;
  }

  /** Sends a request with a fresh id; resolves with its final reply (ack done, error, pong, status). */
  async request(msg: Record<string, unknown>, ms = 20_000): Promise<ServerMessage> {
    const id = `q${this.nextId++}`;
    this.ws.send(JSON.stringify({ ...msg, id }));
    return this.waitFor(`reply to ${String(msg.op)} ${id}`, (m) => 'id' in m && m.id === id && (m.op !== 'ack' || m.stage === 'done'), ms);
  }

  /** Sends a request without waiting; returns its id. */
  post(msg: Record<string, unknown>): string {
    const id = `q${this.nextId++}`;
    this.ws.send(JSON.stringify({ ...msg, id }));
    return id;
  }

  repliesTo(id: string): ServerMessage[] {
    return this.messages.filter((m) => 'id' in m && m.id === id);
  }

  /** The first message, received or to come, that satisfies `pred`; rejects after `ms`. */
  waitFor(what: string, pred: (m: ServerMessage) => boolean, ms = 20_000): Promise<ServerMessage> {
    const seen = this.messages.find(pred);
    if (seen) return Promise.resolve(seen);
    return new Promise((resolve, reject) => {
      const w = (m: ServerMessage) => {
        if (!pred(m)) return;
        this.waiters.delete(w);
        clearTimeout(timer);
        resolve(m);
      };
      const timer = setTimeout(() => { this.waiters.delete(w); reject(new Error(`timed out after ${ms} ms waiting for ${what}`)); }, ms);
      this.waiters.add(w);
    });
  }

  close(): void { this.ws.close(); }
}

/** Waits until `bridge` knows robots `ids`. */
export function robotsKnown(bridge: Bridge, ids: string[]): Promise<true> {
  return until(`robots ${ids.join(' ')}`, 10_000, () => ids.every((id) => bridge.radio.robots().some((r) => r.robot === id)));
}

export { until };

const plans = new Map<string, PlanDoc>();

/**
 * A real plan: preset `shape` planned for `robots` robots (R1, R2, …; more than one from default seed pads
 * and one station each), checked by the verifier. Cached: tests share plans.
 */
export function realPlan(shape: string, robots: number): PlanDoc {
  const key = `${shape}/${robots}`;
  const cached = plans.get(key);
  if (cached) return cached;
  const s = shapeFromSpec(shape);
  const own = robots === 1;
  const m = planMulti({ pitch_mm: s.pitch_mm, gravity: true, target: s.voxels, seed: own ? s.seed ?? [] : [], stations: own ? s.stations ?? [] : [] },
    own ? { robots } : { robots, stations: Math.min(robots, 4) });
  const doc = planDocOf(m.header, m.log);
  const v = verifyPlan(doc);
  if (m.report.status !== 'complete' || !v.ok) throw new Error(`test plan ${key}: ${m.report.status}, ${v.problems.length} problems`);
  plans.set(key, doc);
  return doc;
}

/** A motion string as a planner's plan carries it: `type` for 10 s (plus `extra` fields). */
export function mv(type: MotionType, extra: Partial<Motion> = {}): string {
  return encodeMotion({ type, duration_ms: 10_000, ...extra });
}

/** The motions of `robot` in a plan, in time order. */
export function motionsOf(plan: PlanDoc, robot: string): PlanDoc['motions'] {
  return plan.motions.filter((m) => m.robot === robot).sort((a, b) => a.t0 - b.t0);
}

/**
 * A verified plan of about `bytes` bytes as compact JSON: beam:3 for one robot, its robot first turning
 * 180° on the seed and back (its front foot from one end of the three seed voxels to the other) as many
 * times as it takes. Planning a real build that large (cube:13 for 4 robots, 7 MB) takes 30 s; this takes
 * well under one, and the bridge reads, verifies and runs it like any plan.
 */
export function paddedPlan(bytes: number): PlanDoc {
  const base = realPlan('beam:3', 1);
  const start = base.robots[0].start;
  const [back, front] = [start.back.cell, start.front.cell];
  const other: [number, number, number] = [2 * back[0] - front[0], 2 * back[1] - front[1], 2 * back[2] - front[2]];
  const turn = (i: number): PlanDoc['motions'][number] => ({
    robot: base.robots[0].id, t0: i * 10, t1: i * 10 + 10, type: 'turn_180',
    pose: { back: start.back, front: { cell: i % 2 === 0 ? other : front, face: start.front.face } },
  });
  // A turn's JSON with the six-digit times most of them have, and its comma.
  const pairs = Math.max(0, Math.round((bytes - JSON.stringify(base).length) / (2 * (JSON.stringify(turn(99_999)).length + 1))));
  const shift = pairs * 20;
  const motions = [...Array.from({ length: 2 * pairs }, (_, i) => turn(i)), ...base.motions.map((m) => ({ ...m, t0: m.t0 + shift, t1: m.t1 + shift }))];
  const plan = { ...base, motions, stats: { ...base.stats, makespan_s: base.stats.makespan_s + shift, motions: motions.length } };
  const v = verifyPlan(plan);
  if (!v.ok) throw new Error(`padded plan: ${v.problems.length} problems, the first: ${JSON.stringify(v.problems[0])}`);
  return plan;
}

/**
 * This thread's time on a core and waiting for one since it started, ms (Linux /proc/thread-self/schedstat),
 * or null elsewhere. On a loaded machine a stall's wall time is mostly the wait; its time on a core is the
 * work the thread did.
 */
export function threadTimes(): { cpuMs: number; waitMs: number } | null {
  try {
    const [cpu, wait] = readFileSync('/proc/thread-self/schedstat', 'utf8').split(' ').map(Number);
    return { cpuMs: cpu / 1e6, waitMs: wait / 1e6 };
  } catch {
    return null;
  }
}

/**
 * Writes `{"op":"run","id":ID,"plan":PLAN}` to `file` in pieces: 8 MiB buffers freed in this process
 * can leave the allocator warm memory for ws's copy of the frame, which a bridge that has not yet taken a
 * large frame does not have. Returns the file's size in bytes.
 */
export function writeRunFrame(file: string, id: string, plan: PlanDoc): number {
  const text = JSON.stringify({ op: 'run', id, plan });
  const fd = openSync(file, 'w');
  for (let i = 0; i < text.length; i += 32_768) writeSync(fd, text.slice(i, i + 32_768));
  closeSync(fd);
  return Buffer.byteLength(text);
}

/** A frame sent from another process (tests/bridge/send-frame.mjs): its reply once it came, and how to stop it. */
export interface FrameSender { reply(): unknown; error(): string; running(): boolean; stop(): void }

/**
 * Sends the text frame in `file` to the bridge at `url` from another process, as from a browser: the
 * reading and masking of 8 MiB are not this thread's, where the bridge may run.
 */
export function sendFrameFrom(url: string, file: string): FrameSender {
  const proc = spawn(process.execPath, ['tests/bridge/send-frame.mjs', url, file], { stdio: ['ignore', 'pipe', 'pipe'] });
  let out = '';
  let err = '';
  proc.stdout!.on('data', (d: Buffer) => { out += d.toString(); });
  proc.stderr!.on('data', (d: Buffer) => { err += d.toString(); });
  return {
    reply: () => (out.includes('\n') ? JSON.parse(out) : undefined),
    error: () => err,
    running: () => proc.exitCode === null && !out.includes('\n'),
    stop: () => { proc.kill(); },
  };
}
