/**
 * The browser ↔ server WebSocket protocol (docs/protocol.md, "WebSocket messages"): op-tagged JSON,
 * one message per text frame. Schemas (zod) are the single source of the types; the server validates
 * every client message and the browser client validates every server message with the same schemas.
 */
import { z } from 'zod';
import { describe, firstIssue, jsonDepthProblem } from '../schema-issue.ts';
import { MOTION, ROBOT_ID } from './radio.ts';

/** Name and version of the WebSocket protocol; a client's `hello` must name this version. */
export const BRIDGE_PROTOCOL = 'latticework/bridge';
export const BRIDGE_VERSION = 1;

/** Every error code the server sends (closed list; docs/protocol.md says what each means). */
export const ERROR_CODES = [
  'bad_json', 'bad_message', 'unknown_op', 'too_large', 'hello_required', 'version',
  'unknown_robot', 'busy', 'link_down', 'stopped', 'seat', 'no_reply', 'robot_error',
  'blocked', 'bad_plan', 'run_active', 'no_run', 'internal', 'rate_limited',
] as const;
export type ErrorCode = (typeof ERROR_CODES)[number];

/** A client-chosen request id, echoed in every reply to that request. */
export const RequestId = z.union([z.string().min(1).max(64), z.number().int().safe()]);
export type RequestId = z.infer<typeof RequestId>;

const RobotId = z.string().regex(ROBOT_ID, 'robot id: 1-8 letters, digits or _, starting with a letter or digit');
const MotionString = z.string().regex(MOTION, 'motion string: a mnemonic letter then up to 239 of [A-Za-z0-9_.,:;+-=]');

// ---- client → server ----

const req = <Op extends string, S extends z.ZodRawShape>(op: Op, shape: S) =>
  z.strictObject({ op: z.literal(op), id: RequestId, ...shape });

/** Every message a client may send. */
export const ClientMessage = z.discriminatedUnion('op', [
  req('hello', { version: z.number().int(), client: z.string().max(100).optional() }),
  req('ping', {}),
  req('status', {}),
  req('motion', { robot: RobotId, motion: MotionString }),
  req('run', {
    /** A plan file (contracts/plan.md); the server checks its motions. */
    plan: z.unknown(),
    /** Motions already done per robot (skip that many of its motions), to continue a stopped run. */
    start: z.record(RobotId, z.number().int().min(0)).optional(),
    /** Attempts after a fault (seat, robot error) before a robot is stopped; default the server's. */
    retries: z.number().int().min(0).max(10).optional(),
  }),
  req('pause', {}),
  req('resume', {}),
  req('estop', {}),
  req('release', {}),
]);
export type ClientMessage = z.infer<typeof ClientMessage>;
export type ClientOp = ClientMessage['op'];
export const CLIENT_OPS: readonly ClientOp[] = ClientMessage.options.map((o) => o.shape.op.value);

// ---- server → client ----

export const SensorsSchema = z.tuple([z.boolean(), z.boolean(), z.boolean(), z.boolean()]);

export const LinkState = z.enum(['open', 'closed', 'reconnecting']);
export const LinkStatus = z.object({ state: LinkState, path: z.string(), message: z.string().optional() });
export type LinkStatus = z.infer<typeof LinkStatus>;

/** What the bridge knows about one robot. `state` is the robot's own (H line) or `unknown`. */
export const RobotStatus = z.object({
  robot: RobotId,
  state: z.enum(['unknown', 'READY', 'BUSY', 'STOPPED']),
  /** Last sequence number the bridge sent this robot (0: none). */
  seq: z.number().int().min(0),
  sensors: SensorsSchema.optional(),
});
export type RobotStatus = z.infer<typeof RobotStatus>;

export const RunRobotState = z.enum(['running', 'waiting', 'done', 'stopped', 'blocked']);
/**
 * The motion of a run in flight on a robot: its index in the robot's motions, its motion string, ms since
 * the bridge sent it, and ms the bridge expects it to take on the robot (its duration scaled as the robots
 * are: `--time-scale`), so that a client that joins mid-motion can place it in time.
 */
export const RunCurrent = z.object({
  index: z.number().int().min(0), motion: z.string(), elapsed_ms: z.number().min(0), expected_ms: z.number().min(0),
});
/** Where one robot of a run is: `done` of `total` motions finished; `current` while one is in flight; `stoppedAt` when it stopped. */
export const RunRobot = z.object({
  robot: RobotId,
  done: z.number().int().min(0),
  total: z.number().int().min(0),
  state: RunRobotState,
  current: RunCurrent.optional(),
  stoppedAt: z.object({ index: z.number().int().min(0), code: z.enum(ERROR_CODES), message: z.string() }).optional(),
});
export type RunRobot = z.infer<typeof RunRobot>;
export const RunState = z.enum(['running', 'paused', 'done', 'failed', 'stopped']);
export const RunStatus = z.object({
  run: z.string(),
  /** The identity of the plan the run executes (planIdentity of its robots and motions), so that a client can tell whether it holds that plan. */
  plan: z.string().optional(),
  state: RunState,
  reason: z.string().optional(),
  robots: z.array(RunRobot),
});
export type RunStatus = z.infer<typeof RunStatus>;

/**
 * A primitive sent by hand (a `motion` request, from any client) that its robot accepted: its number among
 * the robot's hand moves since `after` (the robot's last run, null when none since the bridge started),
 * and what became of it: `accepted` (running; it should take `expected_ms`), `done` (with the four foot
 * sensors the robot reported at its end), or `failed` (its error code and message).
 */
export const HandStage = z.enum(['accepted', 'done', 'failed']);
const handMove = {
  index: z.number().int().min(0), motion: MotionString, stage: HandStage, expected_ms: z.number().min(0),
  sensors: SensorsSchema.optional(), code: z.enum(ERROR_CODES).optional(), message: z.string().optional(),
};
/**
 * One robot's hand moves since its last run, as a `status` reply gives them: at most the bridge's limit,
 * the oldest beyond it forgotten (`dropped` counts them); `elapsed_ms` since each was accepted.
 */
export const HandLog = z.object({
  robot: RobotId, after: z.string().nullable(), dropped: z.number().int().min(0),
  moves: z.array(z.object({ ...handMove, elapsed_ms: z.number().min(0) })),
});
export type HandLog = z.infer<typeof HandLog>;

export const AckStage = z.enum(['queued', 'written', 'accepted', 'done']);
export type AckStage = z.infer<typeof AckStage>;

const event = <Op extends string, S extends z.ZodRawShape>(op: Op, shape: S) =>
  z.object({ op: z.literal(op), /** Per-stream sequence number (one counter per op). */ seq: z.number().int().min(1), ...shape });

/** Every message the server sends. Unknown extra fields are allowed (newer servers may add some). */
export const ServerMessage = z.discriminatedUnion('op', [
  z.object({
    op: z.literal('hello'), protocol: z.literal(BRIDGE_PROTOCOL), version: z.number().int(),
    server: z.string(), capabilities: z.array(z.string()),
    limits: z.object({
      maxMessageBytes: z.number().int(), maxQueue: z.number().int(),
      /** The client's rate limits (server/rate-limit.ts), absent when the bridge has none or is older. */
      framesPerS: z.number().optional(), framesBurst: z.number().optional(), bytesPerS: z.number().optional(), bytesBurst: z.number().optional(),
    }),
    link: LinkStatus, robots: z.array(RobotStatus),
  }),
  z.object({
    op: z.literal('ack'), id: RequestId, stage: AckStage,
    robot: RobotId.optional(), seq: z.number().int().optional(), run: z.string().optional(),
    /** On a `motion` request's `accepted`: ms the bridge expects it to take on the robot (as RunCurrent's). */
    expected_ms: z.number().min(0).optional(),
  }),
  z.object({ op: z.literal('error'), id: RequestId.nullable(), code: z.enum(ERROR_CODES), message: z.string() }),
  z.object({ op: z.literal('pong'), id: RequestId, time: z.number() }),
  z.object({
    op: z.literal('status'), id: RequestId, link: LinkStatus, robots: z.array(RobotStatus), run: RunStatus.nullable(),
    /** Each robot's hand moves since its last run (absent from an older bridge). */
    hand: z.array(HandLog).optional(),
    /** Invalid lines from the radio since the bridge started (absent from an older bridge). */
    garbage: z.number().int().min(0).optional(),
  }),
  event('sensor', { robot: RobotId, n: z.number().int().min(0), sensors: SensorsSchema }),
  event('link', LinkStatus.shape),
  /**
   * A robot's state changed. Its own sequence number is `motion_seq` (a status reply's robots[].seq): the
   * event's `seq` is the stream's, as every telemetry op's, and would hide it (absent from an older bridge).
   */
  event('robot', { ...RobotStatus.omit({ seq: true }).shape, motion_seq: z.number().int().min(0).optional() }),
  event('progress', {
    run: z.string(), robot: RobotId, index: z.number().int().min(0), motion: z.string(),
    stage: z.enum(['started', 'done', 'retry', 'failed']),
    /** On `started`: ms the bridge expects the motion to take on the robot (as RunCurrent's). */
    expected_ms: z.number().min(0).optional(),
  }),
  event('run', RunStatus.shape),
  /** A hand-sent primitive accepted, done or failed, told to every client (not only its sender). */
  event('hand', { robot: RobotId, after: z.string().nullable(), ...handMove }),
  /**
   * A line from the radio that was not a valid packet (garbage, bad checksum); rate-limited, so `total`
   * (invalid lines since the bridge started; absent from an older bridge) tells how many were not sent.
   */
  event('radio', { error: z.string(), line: z.string(), total: z.number().int().min(1).optional() }),
]);
export type ServerMessage = z.infer<typeof ServerMessage>;
/** Telemetry: the ops that carry a per-stream `seq` and may be dropped for a slow client. */
export type TelemetryOp = 'sensor' | 'link' | 'robot' | 'progress' | 'run' | 'hand' | 'radio';
/** Every op the server sends; a client ignores one it does not know (a newer server's event). */
export const SERVER_OPS: readonly string[] = ServerMessage.options.map((o) => o.shape.op.value);
export type Telemetry = Extract<ServerMessage, { op: TelemetryOp }>;
/** A telemetry message before the server numbers it. */
export type TelemetryBody = Telemetry extends infer T ? (T extends Telemetry ? Omit<T, 'seq'> : never) : never;

/** Result of parsing one incoming frame: the message, or an error code with a one-line reason. */
export type Parsed<T> =
  | { ok: true; msg: T }
  | { ok: false; code: ErrorCode; message: string; id: RequestId | null };

/**
 * Parses and validates a client frame. Never throws: invalid JSON gives `bad_json`, an op not in
 * the protocol `unknown_op`, anything else wrong `bad_message`; the request id is kept when readable.
 */
export function parseClientMessage(text: string): Parsed<ClientMessage> {
  // JSON.parse of an 8 MiB frame of brackets holds the check thread 5 s; no message nests 64 deep.
  const deep = jsonDepthProblem(text);
  if (deep) return { ok: false, code: 'bad_message', message: `frame ${deep}`, id: null };
  let raw: unknown;
  try { raw = JSON.parse(text); } catch { return { ok: false, code: 'bad_json', message: 'frame is not valid JSON', id: null }; }
  const idResult = RequestId.safeParse((raw as { id?: unknown } | null)?.id);
  const id = idResult.success ? idResult.data : null;
  if (typeof raw !== 'object' || raw === null || Array.isArray(raw)) {
    return { ok: false, code: 'bad_message', message: 'a message is a JSON object with an "op"', id };
  }
  const op = (raw as { op?: unknown }).op;
  if (typeof op !== 'string' || !(CLIENT_OPS as readonly string[]).includes(op)) {
    return { ok: false, code: 'unknown_op', message: `${op === undefined ? 'no op' : `unknown op ${describe(op)}`}; expected one of ${CLIENT_OPS.join(' ')}`, id };
  }
  const r = ClientMessage.safeParse(raw);
  return r.success ? { ok: true, msg: r.data } : { ok: false, code: 'bad_message', message: `${op}: ${firstIssue(r.error, [], 'message')}`, id };
}

/**
 * Parses and validates a server frame (the browser client's side). Never throws. An op this client does
 * not know gives `unknown_op`, which a client ignores: newer servers add events (docs/protocol.md 2.4).
 */
export function parseServerMessage(text: string): Parsed<ServerMessage> {
  let raw: unknown;
  try { raw = JSON.parse(text); } catch { return { ok: false, code: 'bad_json', message: 'frame is not valid JSON', id: null }; }
  const op = (raw as { op?: unknown } | null)?.op;
  if (typeof op === 'string' && !SERVER_OPS.includes(op)) return { ok: false, code: 'unknown_op', message: `unknown op ${JSON.stringify(op).slice(0, 40)}`, id: null };
  const r = ServerMessage.safeParse(raw);
  return r.success ? { ok: true, msg: r.data } : { ok: false, code: 'bad_message', message: firstIssue(r.error, [], 'message'), id: null };
}
