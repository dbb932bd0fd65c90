/**
 * The host side of the radio protocol (docs/protocol.md): per-robot sequence numbers, one motion in
 * flight per robot, retransmission until the robot reports done or an error (the robot de-duplicates),
 * sensor frames, emergency stop, and recovery when the serial link vanishes and returns.
 */
import { EventEmitter } from 'node:events';
import { BROADCAST, decodeRadio, encodeRadio, footSeated, RADIO_VERSION, type RadioPacket, type Sensors } from '../src/core/protocol/radio.ts';
import type { AckStage, ErrorCode, LinkStatus, RobotStatus } from '../src/core/protocol/messages.ts';
import type { LineLink } from './link.ts';

/** Timing of the host, all in ms. */
export interface RadioHostOptions {
  /** Wait this long for any reply to a line before sending it again. */
  ackTimeoutMs?: number;
  /** Consecutive unanswered transmissions before a motion fails with `no_reply`. */
  maxRetries?: number;
  /** Expected run time of a motion on the robot (scaled as the robots are). */
  expectedMs?: (motion: string) => number;
  /** Motions waiting per robot before `send` refuses with `busy`. */
  maxQueue?: number;
  /**
   * Robots known at most (default 1024, the most a plan has: `plan --robots`); an `H` from one more is
   * reported as garbage and ignored. Without a bound a radio that babbles `H` lines from ever new ids
   * grew the table without end: 50 000 of them made every client's hello 2 MB.
   */
  maxRobots?: number;
}

/** How a motion ended (done: with the four foot sensors the robot reported at its end). */
export type MotionResult =
  | { ok: true; robot: string; seq: number; sensors: Sensors }
  | { ok: false; robot: string; seq: number; code: ErrorCode; message: string };

interface Pending {
  motion: string;
  onStage: (stage: AckStage, seq: number) => void;
  resolve: (r: MotionResult) => void;
}

interface InFlight extends Pending {
  seq: number;
  line: string;
  misses: number;
  acked: boolean;
  /** When the robot first said it was running this motion since the link (re)opened. */
  busySince: number;
  /** Busy answers (A) since then that came after the motion's expected end. */
  overdue: number;
  timer: NodeJS.Timeout | null;
}

interface Channel {
  robot: string;
  state: RobotStatus['state'];
  /** Last sequence number used for this robot. */
  seq: number;
  frame: number;
  sensors?: Sensors;
  inflight: InFlight | null;
  queue: Pending[];
}

/**
 * The radio host over one line link. Events: `robot` (RobotStatus), `sensor` ({robot, n, sensors}),
 * `link` (LinkStatus), `garbage` ({line, error, total}: an invalid line from the radio, and how many
 * there have been).
 */
export class RadioHost extends EventEmitter {
  private readonly channels = new Map<string, Channel>();
  private readonly opts: Required<RadioHostOptions>;
  private estopped = false;
  private garbageLines = 0;
  private discovery: NodeJS.Timeout[] = [];
  private readonly onLine = (line: string) => this.receive(line);
  private readonly onStatus = (s: LinkStatus) => this.linkChanged(s);

  constructor(readonly link: LineLink, opts: RadioHostOptions = {}) {
    super();
    this.opts = { ackTimeoutMs: 300, maxRetries: 8, expectedMs: () => 10_000, maxQueue: 64, maxRobots: 1024, ...opts };
    link.on('line', this.onLine);
    link.on('status', this.onStatus);
    if (link.status().state === 'open') this.discover();
  }

  /** Robots that have introduced themselves (H line), in order of first contact. */
  robots(): RobotStatus[] {
    return [...this.channels.values()].map((c) => this.robotStatus(c));
  }

  /** Motions that may wait per robot. */
  get maxQueue(): number { return this.opts.maxQueue; }

  /** How long (ms) a motion string is expected to run on the robot, scaled as the robots are. */
  expectedMs(motion: string): number { return this.opts.expectedMs(motion); }

  /** Invalid lines from the radio since this host started (each reported as `garbage`). */
  get garbage(): number { return this.garbageLines; }

  /** True while an emergency stop holds (until `release`). */
  get stopped(): boolean { return this.estopped; }

  private robotStatus(c: Channel): RobotStatus {
    return { robot: c.robot, state: c.state, seq: c.seq, ...(c.sensors ? { sensors: c.sensors } : {}) };
  }

  /** Asks every robot for its state now and twice more (a `Q` may be lost like any line). */
  private discover(): void {
    for (const t of this.discovery) clearTimeout(t);
    const ask = () => this.write({ t: 'Q', robot: BROADCAST });
    ask();
    this.discovery = [1, 3].map((k) => setTimeout(ask, k * this.opts.ackTimeoutMs));
  }

  private write(p: RadioPacket): boolean {
    return this.link.write(encodeRadio(p));
  }

  /**
   * Queues a motion string for a robot. `onStage` sees `queued`, `written` (handed to the open port)
   * and `accepted` (the robot acknowledged); the promise resolves on done or failure, never rejects.
   * Refused at once (`unknown_robot`, `stopped`, `link_down`, `busy`) when it cannot be queued.
   */
  send(robot: string, motion: string, onStage: (stage: AckStage, seq: number) => void = () => undefined): Promise<MotionResult> {
    const c = this.channels.get(robot);
    const refuse = (code: ErrorCode, message: string) => Promise.resolve<MotionResult>({ ok: false, robot, seq: 0, code, message });
    if (!c) return refuse('unknown_robot', `robot ${robot} has not answered on the radio`);
    if (this.estopped) return refuse('stopped', 'emergency stop is active; release it first');
    if (this.link.status().state !== 'open') return refuse('link_down', `radio link ${this.link.status().path} is ${this.link.status().state}`);
    if (c.queue.length >= this.opts.maxQueue) return refuse('busy', `robot ${robot} already has ${c.queue.length} motions queued`);
    return new Promise((resolve) => {
      c.queue.push({ motion, onStage, resolve });
      onStage('queued', 0);
      this.pump(c);
    });
  }

  private pump(c: Channel): void {
    if (c.inflight || this.estopped || this.link.status().state !== 'open') return;
    const next = c.queue.shift();
    if (!next) return;
    // Numbers never wrap: 2^32 - 1 motions is centuries of building at 10 s a motion.
    c.seq += 1;
    const f: InFlight = {
      ...next, seq: c.seq, line: encodeRadio({ t: 'M', robot: c.robot, seq: c.seq, motion: next.motion }),
      misses: 0, acked: false, busySince: 0, overdue: 0, timer: null,
    };
    c.inflight = f;
    if (this.link.write(f.line)) f.onStage('written', f.seq);
    this.arm(c, this.opts.ackTimeoutMs);
  }

  private arm(c: Channel, ms: number): void {
    const f = c.inflight;
    if (!f) return;
    if (f.timer) clearTimeout(f.timer);
    f.timer = setTimeout(() => this.timeout(c), ms);
  }

  private timeout(c: Channel): void {
    const f = c.inflight;
    if (!f) return;
    f.timer = null;
    if (this.link.status().state !== 'open') return; // resent when the link returns
    if (++f.misses > this.opts.maxRetries) {
      this.settle(c, { ok: false, robot: c.robot, seq: f.seq, code: 'no_reply', message: `robot ${c.robot} did not answer motion ${f.seq} after ${this.opts.maxRetries} retransmissions` });
      return;
    }
    this.link.write(f.line);
    this.arm(c, this.opts.ackTimeoutMs);
  }

  private settle(c: Channel, r: MotionResult): void {
    const f = c.inflight;
    if (!f) return;
    if (f.timer) clearTimeout(f.timer);
    c.inflight = null;
    f.resolve(r);
    this.pump(c);
  }

  private ignore(line: string, error: string): void {
    this.emit('garbage', { line: line.slice(0, 80), error, total: ++this.garbageLines });
  }

  private receive(line: string): void {
    const d = decodeRadio(line);
    if (!d.ok) { this.ignore(line, d.error); return; }
    const p = d.packet;
    if (p.t === 'M' || p.t === 'X' || p.t === 'R' || p.t === 'Q') return; // our own kind of packet echoed back
    if (p.t === 'H') {
      if (p.version !== RADIO_VERSION) {
        this.ignore(line, `robot ${p.robot} speaks radio protocol ${p.version}, this bridge ${RADIO_VERSION}: ignored`);
        return;
      }
      if (!this.channels.has(p.robot) && this.channels.size >= this.opts.maxRobots) {
        this.ignore(line, `robot ${p.robot} ignored: the bridge already knows ${this.opts.maxRobots} robots`);
        return;
      }
      this.hello(p.robot, p.state, p.last);
      return;
    }
    const c = this.channels.get(p.robot);
    if (!c) return; // not introduced yet: its H will follow the next Q
    if (p.t === 'S') {
      // Frames can be duplicated or reordered by retransmission; a frame number going back is stale.
      if (p.n <= c.frame) return;
      c.frame = p.n;
      c.sensors = p.sensors;
      this.emit('sensor', { robot: c.robot, n: p.n, sensors: p.sensors });
      return;
    }
    const f = c.inflight;
    if (!f || p.seq !== f.seq) return; // duplicate or late reply to a motion already settled
    if (p.t === 'A') {
      if (!f.acked) { f.acked = true; f.onStage('accepted', f.seq); }
      const now = Date.now();
      if (!f.busySince) f.busySince = now;
      f.misses = 0;
      const expected = this.opts.expectedMs(f.motion);
      const busy = now - f.busySince;
      if (busy > expected) f.overdue++;
      // Both the time and the count: a host that was not scheduled for a while (a loaded machine) sees
      // the time pass at once, and its first re-ask after that can still find the robot a moment before
      // its `D`; a robot that is really stuck answers busy to every re-ask, one per ack timeout.
      if (busy > expected * 3 + this.opts.ackTimeoutMs * (this.opts.maxRetries + 1) && f.overdue > this.opts.maxRetries) {
        this.settle(c, { ok: false, robot: c.robot, seq: f.seq, code: 'no_reply', message: `robot ${c.robot} still busy with motion ${f.seq} after ${busy} ms` });
        return;
      }
      // Ask again once the motion should be over, in case the done line is lost.
      this.arm(c, Math.max(0, expected - busy) + this.opts.ackTimeoutMs);
    } else if (p.t === 'D') {
      if (!f.acked) { f.acked = true; f.onStage('accepted', f.seq); }
      if (!footSeated(p.foot, p.sensors)) {
        this.settle(c, { ok: false, robot: c.robot, seq: f.seq, code: 'seat', message: `robot ${c.robot} reported done but foot ${p.foot} is not seated on both sensors` });
      } else {
        c.sensors = p.sensors;
        this.settle(c, { ok: true, robot: c.robot, seq: f.seq, sensors: p.sensors });
      }
    } else {
      const code: ErrorCode = p.code === 'SEAT' ? 'seat' : p.code === 'STOPPED' ? 'stopped' : p.code === 'BUSY' ? 'busy' : 'robot_error';
      const what = { SEAT: 'a foot did not seat (tactile sensors not both engaged)', STOPPED: 'the robot is stopped', BUSY: 'the robot was busy', MOTION: 'the robot refused the motion string' }[p.code];
      this.settle(c, { ok: false, robot: c.robot, seq: f.seq, code, message: `robot ${c.robot}, motion ${f.seq} (${f.motion.slice(0, 40)}): ${what}` });
    }
  }

  private hello(robot: string, state: RobotStatus['state'], last: number): void {
    let c = this.channels.get(robot);
    if (!c) {
      c = { robot, state, seq: last, frame: 0, inflight: null, queue: [] };
      this.channels.set(robot, c);
    }
    c.state = state;
    // Never reuse a number the robot has seen, or it would ignore the motion as a duplicate.
    if (!c.inflight) c.seq = Math.max(c.seq, last);
    // A robot rebooted mid-run restarts its sensor frames.
    if (last === 0) c.frame = 0;
    if (this.estopped && state !== 'STOPPED') this.write({ t: 'X', robot });
    this.emit('robot', this.robotStatus(c));
    this.pump(c);
  }

  private linkChanged(s: LinkStatus): void {
    this.emit('link', s);
    if (s.state !== 'open') {
      // Nothing can be written now: hold every motion in flight, unanswered, until the link returns.
      for (const c of this.channels.values()) {
        if (c.inflight?.timer) { clearTimeout(c.inflight.timer); c.inflight.timer = null; }
      }
      return;
    }
    if (this.estopped) this.write({ t: 'X', robot: BROADCAST });
    this.discover();
    for (const c of this.channels.values()) {
      const f = c.inflight;
      if (!f) { this.pump(c); continue; }
      f.misses = 0;
      f.busySince = 0;
      f.overdue = 0;
      if (this.link.write(f.line) && !f.acked) f.onStage('written', f.seq);
      this.arm(c, this.opts.ackTimeoutMs);
    }
  }

  /**
   * Emergency stop: writes `X _` three times at once (a line may be lost), fails every motion in
   * flight or queued with `stopped`, and refuses new motions until `release`. Returns false when the
   * link is down (the stop is then sent as soon as it returns).
   */
  estop(): boolean {
    this.estopped = true;
    let written = false;
    for (let k = 0; k < 3; k++) written = this.write({ t: 'X', robot: BROADCAST }) || written;
    // Every robot answers Q with H; one that does not say STOPPED gets its own X (see `hello`).
    if (written) this.discover();
    for (const c of this.channels.values()) {
      const waiting = c.queue.splice(0);
      if (c.inflight) this.settle(c, { ok: false, robot: c.robot, seq: c.inflight.seq, code: 'stopped', message: `emergency stop: motion ${c.inflight.seq} of ${c.robot} aborted` });
      for (const w of waiting) w.resolve({ ok: false, robot: c.robot, seq: 0, code: 'stopped', message: 'emergency stop: queued motion dropped' });
    }
    return written;
  }

  /** Clears an emergency stop on the host and the robots (`R _`, sent three times). */
  release(): boolean {
    this.estopped = false;
    let written = false;
    for (let k = 0; k < 3; k++) written = this.write({ t: 'R', robot: BROADCAST }) || written;
    return written;
  }

  /** Detaches from the link and clears every timer; motions still pending fail with `link_down`. */
  dispose(): void {
    this.link.off('line', this.onLine);
    this.link.off('status', this.onStatus);
    for (const t of this.discovery) clearTimeout(t);
    for (const c of this.channels.values()) {
      for (const w of c.queue.splice(0)) w.resolve({ ok: false, robot: c.robot, seq: 0, code: 'link_down', message: 'bridge shutting down' });
      if (c.inflight) this.settle(c, { ok: false, robot: c.robot, seq: c.inflight.seq, code: 'link_down', message: 'bridge shutting down' });
    }
  }
}
