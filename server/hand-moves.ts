/**
 * What each robot was told by hand since its last run: the primitives (`motion` requests, from any client)
 * it accepted, and what became of each. A client that joins later (a reloaded page, a second one) draws
 * the robot from where that run left it through these moves (docs/app.md, Drive). Memory is bounded: at
 * most `limit` moves a robot, the oldest forgotten beyond it (and counted, so a client knows it cannot
 * place the robot).
 */
import type { ErrorCode, HandLog, Sensors, ServerMessage } from '../src/core/protocol/index.ts';

/** Hand moves kept per robot by default: a person sends them one at a time, so this is hours of work. */
export const HAND_MOVES_KEPT = 128;

type HandEvent = Omit<Extract<ServerMessage, { op: 'hand' }>, 'seq'>;
interface Move { index: number; motion: string; stage: HandEvent['stage']; expected_ms: number; acceptedAt: number; sensors?: Sensors; code?: ErrorCode; message?: string }
interface Log { after: string | null; dropped: number; next: number; moves: Move[] }

export class HandMoves {
  private readonly logs = new Map<string, Log>();

  constructor(private readonly limit = HAND_MOVES_KEPT) {}

  /** A run that uses `robots` started: their hand moves from before it no longer say where they are. */
  runStarted(run: string, robots: Iterable<string>): void {
    for (const robot of robots) this.logs.set(robot, { after: run, dropped: 0, next: 0, moves: [] });
  }

  /**
   * `robot` accepted `motion`: returns its event, and a function that settles it (done with the sensors
   * the robot reported at its end, or failed) and returns that event.
   */
  accepted(robot: string, motion: string, expected_ms: number): { event: HandEvent; settle: (r: { sensors?: Sensors } | { code: ErrorCode; message: string }) => HandEvent } {
    let log = this.logs.get(robot);
    if (!log) { log = { after: null, dropped: 0, next: 0, moves: [] }; this.logs.set(robot, log); }
    const move: Move = { index: log.next++, motion, stage: 'accepted', expected_ms, acceptedAt: Date.now() };
    log.moves.push(move);
    if (log.moves.length > this.limit) { log.moves.shift(); log.dropped++; }
    const { after } = log;
    const event = (): HandEvent => {
      const { acceptedAt: _a, ...m } = move;
      return { op: 'hand', robot, after, ...m };
    };
    return {
      event: event(),
      settle: (r) => {
        if ('code' in r) Object.assign(move, { stage: 'failed', code: r.code, message: r.message });
        else Object.assign(move, { stage: 'done' }, r.sensors ? { sensors: r.sensors } : {});
        return event();
      },
    };
  }

  /** Every robot's hand moves since its last run (a `status` reply's `hand`). */
  status(): HandLog[] {
    const now = Date.now();
    return [...this.logs].map(([robot, l]) => ({
      robot, after: l.after, dropped: l.dropped,
      moves: l.moves.map(({ acceptedAt, ...m }) => ({ ...m, elapsed_ms: Math.max(0, now - acceptedAt) })),
    }));
  }
}
