/**
 * Virtual robots that speak the radio protocol (docs/protocol.md) exactly as firmware must: de-duplicate
 * by sequence number, acknowledge, run one motion at a time with simulated servo timing, stream their
 * four tactile sensors, and report done only once both sensors of the newly placed foot are engaged.
 * Faults can be injected: lost and duplicated packets, slow replies, a foot that fails to seat, and a
 * foot that reads no contact at the end of a motion.
 */
import { BROADCAST, decodeRadio, encodeRadio, RADIO_VERSION, type Foot, type RadioError, type RadioPacket, type RobotState, type Sensors } from '../src/core/protocol/radio.ts';
import type { LineLink } from './link.ts';
import type { MotionModel } from './motion-model.ts';

/** Injected faults. Probabilities apply to every line, in both directions, independently. */
export interface VirtualFaults {
  /** Probability that a line is lost, 0..1. */
  drop?: number;
  /** Probability that a line is delivered twice, 0..1. */
  dup?: number;
  /** Extra delay before each line a robot sends, in ms (real time, not scaled). */
  slowMs?: number;
  /**
   * Per robot, the motions (0-based count of motions it has completed before) whose landing foot
   * never seats: one tactile sensor stays open on every attempt, so the motion ends in error SEAT.
   */
  seatFail?: Record<string, number[]>;
  /**
   * Per robot, the motions (counted as `seatFail`) at whose end the foot that stayed put (for a motion
   * that lands no foot, the back one) reads no contact: the motion is done (its landing foot seated), but
   * the robot's sensors say it is not standing as it should. The foot reads none until it is moved again.
   */
  footOff?: Record<string, number[]>;
  /** Seed of the fault generator (deterministic runs). */
  seed?: number;
}

/**
 * Parses specs `ROBOT:COUNT` of a fault flag (`--seat-fail`, `--foot-off`: the motion of ROBOT after COUNT
 * completed ones) into per-robot counts for the virtual robots R1..R`robots`; returns a one-line error
 * naming `flag` for a bad spec or a robot that is not one of them (its fault would never happen, and a
 * run relying on it would pass for nothing).
 */
export function parseRobotCounts(flag: string, specs: readonly string[], robots: number): { ok: true; counts: Record<string, number[]> } | { ok: false; error: string } {
  const counts: Record<string, number[]> = {};
  for (const spec of specs) {
    const m = /^([A-Za-z0-9]\w{0,7}):(\d{1,9})$/.exec(spec);
    if (!m) return { ok: false, error: `${flag} wants ROBOT:COUNT (e.g. R1:5), not ${JSON.stringify(spec)}` };
    if (!/^R[1-9]\d*$/.test(m[1]) || Number(m[1].slice(1)) > robots) return { ok: false, error: `${flag} names ${m[1]}, but the virtual robots are R1 to R${robots}` };
    (counts[m[1]] ??= []).push(Number(m[2]));
  }
  return { ok: true, counts };
}

/** One motion attempt a virtual robot executed: what a test asserts "exactly once" on. */
export interface ExecutedMotion {
  robot: string;
  seq: number;
  motion: string;
  outcome: 'done' | 'seat' | 'stopped';
  /** Wall-clock ms when the attempt started and ended. */
  started: number;
  t: number;
}

export interface VirtualRobotOptions {
  model: MotionModel;
  /** Multiplies every simulated duration: 1 is real time, 0.001 runs a 10 s step in 10 ms. */
  timeScale: number;
  faults?: VirtualFaults;
  /** Called for every finished motion attempt. */
  onExecuted?: (e: ExecutedMotion) => void;
}

/** Time a foot may take to seat before the robot gives up with SEAT, nominal seconds. */
const SEAT_TIMEOUT_S = 2;

type Outcome = { kind: 'busy' } | { kind: 'done'; foot: Foot; sensors: Sensors } | { kind: 'error'; code: RadioError };

/** mulberry32: small, fast, seeded. */
function prng(seed: number): () => number {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

/** One robot's firmware state machine. */
class VirtualRobot {
  state: RobotState = 'READY';
  /** Highest sequence number accepted, and what became of it. */
  private last = 0;
  private outcome: Outcome | null = null;
  private motion = '';
  private started = 0;
  private sensors: Sensors = [true, true, true, true];
  private frame = 0;
  private completed = 0;
  private timers: NodeJS.Timeout[] = [];

  constructor(readonly id: string, private readonly opts: VirtualRobotOptions, private readonly send: (p: RadioPacket) => void) {}

  hello(): void {
    this.send({ t: 'H', robot: this.id, version: RADIO_VERSION, state: this.state, last: this.last });
  }

  handle(p: RadioPacket): void {
    switch (p.t) {
      case 'Q': this.hello(); return;
      case 'X': this.stop(); this.hello(); return;
      case 'R': if (this.state === 'STOPPED') this.state = 'READY'; this.hello(); return;
      case 'M': this.onMotion(p.seq, p.motion); return;
      default: return; // robot → host packets heard on a shared radio are not for us
    }
  }

  private reply(seq: number, o: Outcome): void {
    if (o.kind === 'busy') this.send({ t: 'A', robot: this.id, seq });
    else if (o.kind === 'done') this.send({ t: 'D', robot: this.id, seq, foot: o.foot, sensors: o.sensors });
    else this.send({ t: 'E', robot: this.id, seq, code: o.code });
  }

  private onMotion(seq: number, motion: string): void {
    if (seq === this.last && this.outcome) { this.reply(seq, this.outcome); return; } // retransmission: replay
    if (seq < this.last) return; // stale duplicate of an older motion: the host has moved on
    if (this.state === 'STOPPED') { this.send({ t: 'E', robot: this.id, seq, code: 'STOPPED' }); return; }
    if (this.state === 'BUSY') { this.send({ t: 'E', robot: this.id, seq, code: 'BUSY' }); return; }
    // Firmware decodes the string before moving; one it cannot read is refused, and remembered as the
    // outcome of this seq so a retransmission gets the same answer.
    try { this.opts.model.durationS(motion); } catch {
      this.last = seq;
      this.outcome = { kind: 'error', code: 'MOTION' };
      this.reply(seq, this.outcome);
      return;
    }
    this.last = seq;
    this.motion = motion;
    this.started = Date.now();
    this.outcome = { kind: 'busy' };
    this.state = 'BUSY';
    this.reply(seq, this.outcome);
    this.execute(seq, motion);
  }

  private setSensor(i: number, on: boolean): void {
    this.sensors = this.sensors.map((v, k) => (k === i ? on : v)) as Sensors;
    this.send({ t: 'S', robot: this.id, n: ++this.frame, sensors: this.sensors });
  }

  private later(ms: number, fn: () => void): void {
    const t = setTimeout(() => { this.timers = this.timers.filter((x) => x !== t); fn(); }, ms);
    this.timers.push(t);
  }

  private execute(seq: number, motion: string): void {
    const { model, timeScale } = this.opts;
    const foot = model.placedFoot(motion);
    const ms = model.durationS(motion) * 1000 * timeScale;
    const failing = this.opts.faults?.seatFail?.[this.id]?.includes(this.completed) ?? false;
    if (foot === '-') { this.later(ms, () => this.finish(seq, foot)); return; }
    const [s1, s2] = foot === 'B' ? [0, 1] : [2, 3];
    this.setSensor(s1, false);
    this.setSensor(s2, false);
    // The foot lands at the end of the motion; its two corners touch down a moment apart.
    this.later(ms, () => {
      this.setSensor(s1, true);
      if (failing) this.later(SEAT_TIMEOUT_S * 1000 * timeScale, () => this.fail(seq, 'SEAT'));
      else this.later(ms * 0.05, () => { this.setSensor(s2, true); this.finish(seq, foot); });
    });
  }

  private finish(seq: number, foot: Foot): void {
    if (this.opts.faults?.footOff?.[this.id]?.includes(this.completed)) {
      const off = foot === 'B' ? [2, 3] : [0, 1];
      for (const i of off) this.setSensor(i, false);
    }
    this.state = 'READY';
    this.completed++;
    this.outcome = { kind: 'done', foot, sensors: this.sensors };
    this.opts.onExecuted?.({ robot: this.id, seq, motion: this.motion, outcome: 'done', started: this.started, t: Date.now() });
    this.reply(seq, this.outcome);
  }

  private fail(seq: number, code: RadioError): void {
    this.state = 'READY';
    this.outcome = { kind: 'error', code };
    this.opts.onExecuted?.({ robot: this.id, seq, motion: this.motion, outcome: 'seat', started: this.started, t: Date.now() });
    this.reply(seq, this.outcome);
  }

  /** Emergency stop: abort the running motion (it ends in error STOPPED) and refuse motions until R. */
  private stop(): void {
    for (const t of this.timers) clearTimeout(t);
    this.timers = [];
    if (this.state === 'BUSY') {
      this.outcome = { kind: 'error', code: 'STOPPED' };
      this.opts.onExecuted?.({ robot: this.id, seq: this.last, motion: this.motion, outcome: 'stopped', started: this.started, t: Date.now() });
    }
    this.state = 'STOPPED';
  }

  dispose(): void {
    for (const t of this.timers) clearTimeout(t);
    this.timers = [];
  }
}

/**
 * N virtual robots sharing one radio line (each answers only its own address and `*`), with the
 * injected faults applied to the line. Garbage and bad checksums are ignored, as firmware must:
 * a robot cannot tell whom a corrupted line was for, and the host retransmits.
 */
export class VirtualRadio {
  readonly robots: VirtualRobot[];
  private readonly random: () => number;
  private readonly onLine = (line: string) => this.receive(line);

  constructor(private readonly link: LineLink, ids: string[], private readonly opts: VirtualRobotOptions) {
    this.random = prng(opts.faults?.seed ?? 1);
    this.robots = ids.map((id) => new VirtualRobot(id, opts, (p) => this.transmit(p)));
    link.on('line', this.onLine);
  }

  /** Every robot announces itself, as firmware does on power-up. */
  boot(): void {
    for (const r of this.robots) r.hello();
  }

  /** How many copies of a line survive the radio: 0, 1 or 2. */
  private copies(): number {
    const f = this.opts.faults;
    if (f?.drop && this.random() < f.drop) return 0;
    return f?.dup && this.random() < f.dup ? 2 : 1;
  }

  private receive(line: string): void {
    for (let c = this.copies(); c > 0; c--) {
      const d = decodeRadio(line);
      if (!d.ok) return;
      for (const r of this.robots) if (d.packet.robot === r.id || d.packet.robot === BROADCAST) r.handle(d.packet);
    }
  }

  private transmit(p: RadioPacket): void {
    const line = encodeRadio(p);
    const n = this.copies();
    const slow = this.opts.faults?.slowMs ?? 0;
    for (let c = 0; c < n; c++) {
      if (slow > 0) setTimeout(() => this.link.write(line), slow);
      else this.link.write(line);
    }
  }

  dispose(): void {
    this.link.off('line', this.onLine);
    for (const r of this.robots) r.dispose();
  }
}
