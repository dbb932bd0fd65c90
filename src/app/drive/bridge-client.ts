import {
  BRIDGE_VERSION, parseServerMessage,
  type AckStage, type ClientMessage, type ErrorCode, type HandLog, type LinkStatus, type RequestId, type RobotStatus, type RunStatus,
  type Sensors, type ServerMessage,
} from '../../core/protocol/index.ts';
import { decodeMotion } from '../../core/robot/motion-string.ts';

/** The part of a browser WebSocket the client uses, so Node tests can pass a fake. */
export interface SocketLike {
  readonly readyState: number;
  send(text: string): void;
  close(): void;
  onopen: (() => void) | null;
  onclose: ((e: { code: number; reason: string }) => void) | null;
  onerror: (() => void) | null;
  onmessage: ((e: { data: unknown }) => void) | null;
}

export type ConnectionState = 'offline' | 'connecting' | 'connected';

/** One line of the command log: a request and how far it got. */
export interface LogEntry {
  id: RequestId;
  op: string;
  summary: string;
  /** Latest acknowledgement stage, 'sent' before any, or 'error'. */
  stage: AckStage | 'sent' | 'error';
  error?: string;
  at: number;
  /** The run a `run` request started (its `ack queued`). */
  run?: string;
}

/**
 * The motion of a run a robot last reported on (a `progress` event, or a status naming the motion in
 * flight): its index in the robot's motions, and for `started` when it started (the client's clock, ms:
 * when the event came, or a status's `elapsed_ms` before it) and how long the bridge expects it to take.
 */
export interface RunMotionView { index: number; motion: string; stage: 'started' | 'done' | 'retry' | 'failed'; at: number; expected_ms?: number }

/**
 * A primitive sent by hand to a robot (by any client) that the robot accepted, as the bridge told it: its
 * number since the robot's last run, when it was accepted (the client's clock, ms: when the event came, or
 * a status's `elapsed_ms` before it), how long it should take, and its outcome.
 */
export interface HandMoveView {
  index: number; motion: string; stage: 'accepted' | 'done' | 'failed'; at: number; expected_ms: number;
  sensors?: Sensors; code?: ErrorCode; message?: string;
}
/** One robot's hand moves since its last run (`after`, null: none since the bridge started); `dropped`: forgotten by the bridge. */
export interface HandLogView { after: string | null; dropped: number; moves: HandMoveView[] }

/** A motion string's primitive (`SF:d=10000` → step_forward), or the string itself if it does not decode. */
export function motionName(s: string): string {
  try { return decodeMotion(s).type; } catch { return s; }
}

/**
 * What a robot was told by hand since its last run, for the Drive tab's robot table: how many moves (the
 * ones the bridge forgot included) since which run, and the last with its outcome, e.g. `2 since run-1:
 * last step_forward done`. `lastRun` names the run when the bridge has no list for the robot (none told
 * since that run).
 */
export function handMovesNote(log: HandLogView | undefined, lastRun: string | null): string {
  const since = log ? log.after : lastRun;
  const when = since ? ` since ${since}` : ' since the bridge started';
  const last = log?.moves.at(-1);
  if (!log || !last) return `none${when}`;
  const outcome = last.stage === 'failed' ? `failed${last.code ? ` (${last.code})` : ''}` : last.stage === 'accepted' ? 'under way' : 'done';
  return `${log.dropped + log.moves.length}${when}: last ${motionName(last.motion)} ${outcome}${log.dropped ? ` (${log.dropped} forgotten by the bridge)` : ''}`;
}

export interface RobotView extends RobotStatus {
  /** Sensor frames received for this robot (the server's per-robot frame number `n`). */
  sensorFrames: number;
}

type Request = ClientMessage extends infer M ? (M extends ClientMessage ? Omit<M, 'id'> : never) : never;

/** Heartbeat: ping this often, and call the link dead when no pong came for two periods. */
export const PING_MS = 5000;
const OPEN = 1;

/**
 * Browser side of the bridge protocol (src/core/protocol): hello first, request ids echoed in acks,
 * staged acknowledgements tracked per request, telemetry (sensor, link, robot, run, progress) folded
 * into a state the Drive tab renders. Every server frame is validated with the shared schemas; a bad
 * one is logged as a problem, never thrown. The design and simulation never wait on this.
 */
export class BridgeClient {
  state: ConnectionState = 'offline';
  /** Why the client is offline (shown to the user), or ''. */
  reason = '';
  server = '';
  link: LinkStatus | null = null;
  run: RunStatus | null = null;
  /** Per robot, the motion of the current run it last reported on (cleared when another run starts). */
  readonly runMotions = new Map<string, RunMotionView>();
  readonly robots = new Map<string, RobotView>();
  /**
   * Per robot, the primitives sent to it by hand since its last run, by any client (the bridge's `hand`
   * events and its status). Kept when the connection drops (the last known); a status replaces them.
   */
  readonly hand = new Map<string, HandLogView>();
  readonly log: LogEntry[] = [];
  /** Malformed or unexpected server frames, newest last (at most 50). */
  readonly problems: string[] = [];
  private socket: SocketLike | null = null;
  private nextId = 1;
  private helloId: RequestId | null = null;
  private lastPong = 0;
  private pingTimer: ReturnType<typeof setInterval> | null = null;
  private listeners: (() => void)[] = [];
  private url = '';
  private retryTimer: ReturnType<typeof setTimeout> | null = null;
  /** Consecutive failed reconnects since the link was last up (backoff 1 s, 2 s, 4 s … 15 s). */
  private retries = 0;

  /** `now` is the client's clock (ms), which every time it keeps is on (RunMotionView.at). */
  constructor(private readonly open: (url: string) => SocketLike, readonly now: () => number = () => Date.now(), private readonly logLimit = 200) {}

  onChange(fn: () => void): void { this.listeners.push(fn); }
  private changed(): void { for (const l of this.listeners) l(); }

  /**
   * Opens the connection. Once it has been up, losing it (server restart, network) reconnects with
   * backoff until disconnect() is called; a server that was never reachable is reported, not retried.
   */
  connect(url: string): void {
    this.disconnect('');
    this.url = url;
    this.open_();
  }

  private open_(): void {
    const url = this.url;
    this.state = 'connecting';
    this.reason = '';
    let ws: SocketLike;
    try { ws = this.open(url); } catch (e) {
      this.state = 'offline';
      this.reason = `cannot connect to ${url}: ${(e as Error).message}`;
      this.changed();
      return;
    }
    this.socket = ws;
    let opened = false;
    ws.onopen = () => {
      opened = true;
      this.helloId = this.send({ op: 'hello', version: BRIDGE_VERSION, client: 'latticework app' }, 'hello');
    };
    ws.onmessage = (e) => this.receive(e.data);
    ws.onerror = () => {};
    ws.onclose = (e) => {
      if (this.socket !== ws) return;
      this.stopHeartbeat();
      this.socket = null;
      this.state = 'offline';
      this.lost('connection lost');
      if (opened || this.retries > 0) {
        const delay = Math.min(15_000, 1000 * 2 ** this.retries++);
        this.reason = `connection lost${e.reason ? `: ${e.reason}` : ''} (code ${e.code}); reconnecting in ${delay / 1000} s`;
        this.retryTimer = setTimeout(() => { this.retryTimer = null; this.open_(); }, delay);
      } else {
        this.reason = `bridge not reachable at ${url}; design and simulation keep working (start it with: latticework serve --app dist)`;
      }
      this.changed();
    };
    this.changed();
  }

  disconnect(reason = 'disconnected'): void {
    this.stopHeartbeat();
    if (this.retryTimer) clearTimeout(this.retryTimer);
    this.retryTimer = null;
    this.retries = 0;
    const ws = this.socket;
    this.socket = null;
    if (ws) { ws.onclose = null; ws.close(); this.lost('disconnected'); }
    if (this.state !== 'offline' || reason) { this.state = 'offline'; this.reason = reason; this.changed(); }
  }

  /** Sends a request and logs it; returns its id, or null when not connected (the log says so). */
  request(msg: Request, summary: string = msg.op): RequestId | null {
    if (this.state !== 'connected') {
      this.addLog({ id: `local-${this.nextId++}`, op: msg.op, summary, stage: 'error', error: 'not connected to the bridge', at: this.now() });
      return null;
    }
    return this.send(msg, summary);
  }

  /** Emergency stop: sent ahead of anything else the client might queue, logged like any request. */
  estop(): RequestId | null { return this.request({ op: 'estop' }, 'EMERGENCY STOP'); }

  private send(msg: Request, summary: string): RequestId {
    const id = this.nextId++;
    this.addLog({ id, op: msg.op, summary, stage: 'sent', at: this.now() });
    this.socket?.send(JSON.stringify({ ...msg, id }));
    return id;
  }

  /**
   * The connection is gone: a request still waiting for its outcome will never hear it on this socket, so
   * it says so instead of showing `queued` for ever, and what the bridge last said about the radio, the
   * robots and the run is no longer known (a reconnect asks again).
   */
  private lost(why: string): void {
    for (const e of this.log) {
      if (e.stage === 'done' || e.stage === 'error') continue;
      e.stage = 'error';
      e.error = `${why} before the bridge answered${e.op === 'run' || e.op === 'motion' ? '; it may still be running there (its state shows after reconnecting)' : ''}`;
    }
    this.link = null;
    this.run = null;
    this.runMotions.clear();
    for (const [id, r] of this.robots) this.robots.set(id, { ...r, state: 'unknown' });
  }

  private addLog(e: LogEntry): void {
    this.log.push(e);
    if (this.log.length > this.logLimit) this.log.splice(0, this.log.length - this.logLimit);
    this.changed();
  }

  private entry(id: RequestId | null): LogEntry | undefined {
    if (id === null) return undefined;
    for (let i = this.log.length - 1; i >= 0; i--) if (this.log[i].id === id) return this.log[i];
    return undefined;
  }

  /** Adds a line to the problems shown under the log (at most 50 kept). */
  note(text: string): void { this.problem(text); }

  private problem(text: string): void {
    this.problems.push(text);
    if (this.problems.length > 50) this.problems.shift();
    this.changed();
  }

  /** Handles one frame from the server. Exposed for tests through the fake socket's onmessage. */
  private receive(data: unknown): void {
    if (typeof data !== 'string') { this.problem('binary frame from the server ignored'); return; }
    const parsed = parseServerMessage(data);
    // An op this client does not know is a newer bridge's event: ignored (docs/protocol.md 2.4).
    if (!parsed.ok && parsed.code === 'unknown_op') return;
    if (!parsed.ok) { this.problem(`bad message from the server (${parsed.code}): ${parsed.message}`); return; }
    this.apply(parsed.msg);
    this.changed();
  }

  private apply(m: ServerMessage): void {
    switch (m.op) {
      case 'hello':
        this.server = m.server;
        this.link = m.link;
        this.robots.clear();
        for (const r of m.robots) this.robots.set(r.robot, { ...r, sensorFrames: 0 });
        return;
      case 'ack': {
        const e = this.entry(m.id);
        if (e) {
          e.stage = m.stage;
          if (m.run) e.run = m.run;
        }
        if (m.id === this.helloId && m.stage === 'done') {
          this.state = 'connected'; this.retries = 0; this.startHeartbeat();
          // hello carries the link and robots, not the run: ask (unlogged), so a run that went on while
          // the connection was down, or ended with a restarted bridge, shows as it is.
          this.socket?.send(JSON.stringify({ op: 'status', id: this.nextId++ }));
        }
        return;
      }
      case 'error': {
        const e = this.entry(m.id);
        if (e) { e.stage = 'error'; e.error = `${m.code}: ${m.message}`; } else this.problem(`server error ${m.code}: ${m.message}`);
        if (m.id === this.helloId) this.disconnect(`the bridge refused the connection: ${m.message}`);
        return;
      }
      case 'pong': this.lastPong = this.now(); return;
      case 'status':
        this.setRun(m.run);
        if (m.hand) this.setHand(m.hand);
        this.link = m.link;
        for (const r of m.robots) this.robots.set(r.robot, { ...r, sensorFrames: this.robots.get(r.robot)?.sensorFrames ?? 0 });
        return;
      case 'sensor': {
        const r = this.robots.get(m.robot) ?? { robot: m.robot, state: 'unknown' as const, seq: 0, sensorFrames: 0 };
        this.robots.set(m.robot, { ...r, sensors: m.sensors, sensorFrames: r.sensorFrames + 1 });
        return;
      }
      case 'robot': {
        // The robot's own sequence number is `motion_seq`; the event's `seq` is the stream's.
        const prev = this.robots.get(m.robot);
        this.robots.set(m.robot, { robot: m.robot, state: m.state, seq: m.motion_seq ?? prev?.seq ?? 0, sensors: m.sensors ?? prev?.sensors, sensorFrames: prev?.sensorFrames ?? 0 });
        return;
      }
      case 'link': this.link = { state: m.state, path: m.path, ...(m.message ? { message: m.message } : {}) }; return;
      case 'run': {
        const { op: _op, seq: _s, ...run } = m;
        this.setRun(run);
        return;
      }
      case 'progress':
        if (this.run && this.run.run !== m.run) return; // a late report of an earlier run
        this.runMotions.set(m.robot, { index: m.index, motion: m.motion, stage: m.stage, at: this.now(), ...(m.expected_ms !== undefined ? { expected_ms: m.expected_ms } : {}) });
        return;
      case 'hand': {
        const { op: _op, seq: _s, robot, after, ...move } = m;
        let log = this.hand.get(robot);
        if (log?.after !== after) {
          // A robot's first move since another run starts its list; a late outcome of a move from before that run is not one of them.
          if (m.stage !== 'accepted') return;
          log = { after, dropped: 0, moves: [] };
          this.hand.set(robot, log);
        }
        const known = log.moves.find((h) => h.index === m.index);
        if (known) Object.assign(known, move, { at: known.at });
        else log.moves.push({ ...move, at: this.now() });
        return;
      }
      case 'radio': return;
    }
  }

  /**
   * The hand moves a status reports: each robot's list as the bridge has it, a move accepted `elapsed_ms`
   * before now unless this client saw it accepted (its own time is kept, as setRun keeps a run's).
   */
  private setHand(logs: readonly HandLog[]): void {
    const now = this.now();
    const before = new Map(this.hand);
    this.hand.clear();
    for (const { robot, after, dropped, moves } of logs) {
      const old = before.get(robot);
      const seen = old?.after === after ? new Map(old.moves.map((h) => [h.index, h.at])) : null;
      this.hand.set(robot, { after, dropped, moves: moves.map(({ elapsed_ms, ...h }) => ({ ...h, at: seen?.get(h.index) ?? now - elapsed_ms })) });
    }
  }

  /**
   * A run status (a `status` reply or a `run` event). A motion it names in flight is taken as started
   * `elapsed_ms` ago, unless this client already saw that motion start (its own time is kept).
   */
  private setRun(run: RunStatus | null): void {
    if (this.run?.run !== run?.run) this.runMotions.clear();
    this.run = run;
    const now = this.now();
    for (const r of run?.robots ?? []) {
      const c = r.current, seen = this.runMotions.get(r.robot);
      if (!c || (seen && seen.index >= c.index)) continue;
      this.runMotions.set(r.robot, { index: c.index, motion: c.motion, stage: 'started', at: now - c.elapsed_ms, expected_ms: c.expected_ms });
    }
  }

  private startHeartbeat(): void {
    this.lastPong = this.now();
    this.pingTimer = setInterval(() => {
      const ws = this.socket;
      if (ws && this.now() - this.lastPong > 2 * PING_MS + 1000) {
        // A silent link counts as lost: go through the close path (and its reconnect) now, not when TCP notices.
        ws.onclose?.({ code: 4001, reason: 'the bridge stopped answering pings' });
        ws.close();
        return;
      }
      if (this.socket?.readyState === OPEN) this.socket.send(JSON.stringify({ op: 'ping', id: this.nextId++ }));
    }, PING_MS);
  }

  private stopHeartbeat(): void {
    if (this.pingTimer) clearInterval(this.pingTimer);
    this.pingTimer = null;
  }
}
