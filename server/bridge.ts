/**
 * The bridge server: WebSocket clients (browser app, scripts) on one side, the radio link on the other.
 * One node:http server on one port serves the built app (optional) and the WebSocket on `/ws`.
 * Protocols: docs/protocol.md; message schemas: src/core/protocol.
 */
import { createServer, type IncomingMessage, type Server } from 'node:http';
import type { Duplex } from 'node:stream';
import { timingSafeEqual } from 'node:crypto';
import { WebSocketServer, WebSocket, type RawData } from 'ws';
import {
  BRIDGE_PROTOCOL, BRIDGE_VERSION, parseClientMessage,
  type ClientMessage, type ErrorCode, type RequestId, type ServerMessage, type TelemetryBody, type TelemetryOp,
} from '../src/core/protocol/messages.ts';
import type { LineLink } from './link.ts';
import { RadioHost, type RadioHostOptions } from './radio-host.ts';
import { PlanRun } from './plan-run.ts';
import { PlanChecker, type CheckOutcome, type PlanCheckerOptions } from './plan-check.ts';
import type { PlanRead } from './plan-motions.ts';
import { HandMoves } from './hand-moves.ts';
import { decodeMotion } from '../src/core/robot/motion-string.ts';
import { staticFiles } from './static-files.ts';
import { RATE_LIMITS, RateLimiter, type RateLimits } from './rate-limit.ts';

export interface BridgeOptions {
  link: LineLink;
  /** Interface to listen on; default 127.0.0.1. */
  host?: string;
  /** TCP port; 0 picks a free one. */
  port?: number;
  /** Directory of the built app to serve over HTTP on the same port. */
  appDir?: string;
  /** Required from clients that do not connect over loopback (`?token=` or `Authorization: Bearer`). */
  token?: string;
  /** Origins allowed besides same-origin and http(s)://localhost|127.0.0.1|[::1] on any port. */
  allowedOrigins?: string[];
  /**
   * Largest client frame answered normally (default 8 MiB: a plan of tens of thousands of motions);
   * larger gets `too_large`; over 4× it the socket closes (1009).
   */
  maxMessageBytes?: number;
  /** Per-connection rate limits (rate-limit.ts; default RATE_LIMITS); null: none (benchmarks of the bridge's own speed). */
  rateLimit?: RateLimits | null;
  /** WebSocket connections at most (default MAX_CONNECTIONS); one more is refused at the upgrade with 503. */
  maxConnections?: number;
  /** Time a client has to send an HTTP request's headers, an upgrade's too (default HEADERS_TIMEOUT_MS); then 408. */
  headersTimeoutMs?: number;
  /** Interval of WebSocket pings; a client that misses one whole interval is dropped. */
  heartbeatMs?: number;
  /** A client with more than this many bytes unsent gets no telemetry until it catches up. */
  telemetryHighWaterBytes?: number;
  /**
   * A client with more than this many bytes of replies unsent is disconnected (its socket ended): one that
   * sends requests without reading the answers would otherwise grow the server's memory without bound.
   */
  maxUnsentBytes?: number;
  /** Default extra attempts of a faulted plan motion. */
  retries?: number;
  radio?: RadioHostOptions;
  /** Limits of the worker thread that checks `run` plans (plan-check.ts). */
  planCheck?: PlanCheckerOptions;
  /** Server name in `hello`. */
  name?: string;
  /** Hand moves kept per robot since its last run (hand-moves.ts; default HAND_MOVES_KEPT). */
  handMovesKept?: number;
}

interface Client {
  ws: WebSocket;
  greeted: boolean;
  alive: boolean;
  /** Telemetry messages skipped because the client was too slow. */
  dropped: number;
  /**
   * The client's frame in the checker (a run, or a large frame not yet parsed): its request id once
   * known, how to drop the check, and whether an emergency stop came before the id was known.
   */
  checking: { id: RequestId | null; cancel: () => void; stopped: boolean } | null;
  /** Requests that arrived during the check, answered in order after it (replies keep their order); `msg` once parsed. */
  held: { msg?: ClientMessage; frame: Buffer }[];
  /** Bytes of the held frames. */
  heldBytes: number;
  /** Its frame and byte buckets; null when the bridge has no rate limit. */
  limiter: RateLimiter | null;
  /** Set when the client broke the rate limit: its connection is closing and its frames go unread. */
  closing: NodeJS.Timeout | null;
}

/** A `run` request without its plan (the worker reads the plan from the frame text). */
type RunRequest = Omit<Extract<ClientMessage, { op: 'run' }>, 'plan'>;

const LOOPBACK = new Set(['127.0.0.1', '::1', '::ffff:127.0.0.1']);
const LOCAL_HOSTS = new Set(['localhost', '127.0.0.1', '[::1]']);
/** Radio error events per second at most; a babbling radio must not flood the clients. */
const RADIO_EVENTS_PER_S = 20;
/** Requests answered even while the client's run plan is being checked: they must never wait. */
const AT_ONCE: ReadonlySet<ClientMessage['op']> = new Set(['ping', 'status', 'estop']);
/** Requests held per client during its check at most (and frames of maxMessageBytes in all); more get `busy`. */
const MAX_HELD = 64;
/** Frames larger than this are parsed in the checker's thread: JSON.parse of 2 MB holds the loop 40–60 ms. */
const OFF_LOOP_BYTES = 64 << 10;
/**
 * WebSocket connections at most. Each may hold maxUnsentBytes (16 MiB) of replies before it is dropped,
 * so 32 bound that memory to 512 MiB; every telemetry event is sent to each; and a lab has a few browser
 * tabs and scripts, not dozens.
 */
export const MAX_CONNECTIONS = 32;
/**
 * Time for a request's headers (Node's default is 60 s, checked every 30 s): a slowloris client that
 * sends a header line every few seconds holds a socket that long. A browser on any network sends its
 * headers in one packet. Node checks the timeouts every HTTP_CHECK_MS.
 */
const HEADERS_TIMEOUT_MS = 10_000;
const REQUEST_TIMEOUT_MS = 30_000;
const HTTP_CHECK_MS = 1000;
/**
 * Sockets at most, WebSocket connections and HTTP requests (a tab loading the app opens about 6): beyond,
 * Node closes a new socket at once, so that thousands of slow requests cannot take every descriptor.
 */
const MAX_SOCKETS = 256;
/** A client closed for its rate is ended this long after its close frame was sent (its error and close flushed). */
const CLOSE_GRACE_MS = 1000;

/**
 * The bridge: construct with a link (serial or in-memory), `start()` to listen, `close()` to stop.
 * Every client frame is size-checked and schema-validated; a bad one costs an error reply, never the
 * server. Commands are answered on the requesting socket; telemetry is broadcast to greeted clients.
 */
export class Bridge {
  /** The radio side, exposed for composition (serve logs link changes) and tests. */
  readonly radio: RadioHost;
  /** The worker thread that checks run plans, exposed for tests (its thread count). */
  readonly checker: PlanChecker;
  private readonly http: Server;
  private readonly wss: WebSocketServer;
  private readonly clients = new Set<Client>();
  private readonly streams = new Map<TelemetryOp, number>();
  private readonly opts: Required<Omit<BridgeOptions, 'appDir' | 'token' | 'radio' | 'planCheck' | 'handMovesKept' | 'rateLimit'>> & Pick<BridgeOptions, 'appDir' | 'token'> & { rateLimit: RateLimits | null };
  private readonly hand: HandMoves;
  private heartbeat: NodeJS.Timeout | null = null;
  private run: PlanRun | null = null;
  private runs = 0;
  private radioEvents = { second: 0, count: 0 };
  private address = { ws: '', http: '' };

  constructor(options: BridgeOptions) {
    this.opts = {
      host: '127.0.0.1', port: 0, allowedOrigins: [], maxMessageBytes: 8 << 20, heartbeatMs: 15_000,
      telemetryHighWaterBytes: 256 << 10, maxUnsentBytes: 16 << 20, retries: 1, name: 'latticework bridge',
      rateLimit: RATE_LIMITS, maxConnections: MAX_CONNECTIONS, headersTimeoutMs: HEADERS_TIMEOUT_MS, ...options,
    };
    this.radio = new RadioHost(options.link, options.radio);
    this.checker = new PlanChecker(options.planCheck);
    this.hand = new HandMoves(options.handMovesKept);
    const serveApp = options.appDir ? staticFiles(options.appDir) : null;
    const headersTimeout = this.opts.headersTimeoutMs;
    this.http = createServer({
      headersTimeout, requestTimeout: Math.max(headersTimeout, REQUEST_TIMEOUT_MS),
      connectionsCheckingInterval: Math.min(HTTP_CHECK_MS, headersTimeout),
    }, (req, res) => {
      if (serveApp) { void serveApp(req, res); return; }
      res.writeHead(404, { 'content-type': 'text/plain; charset=utf-8' });
      res.end('no app is served here; the WebSocket is at /ws\n');
    });
    // No permessage-deflate (ws's default, said here because it matters): ws would join an inflated plan
    // into one more new 8 MiB buffer on the loop.
    this.wss = new WebSocketServer({ noServer: true, maxPayload: this.opts.maxMessageBytes * 4, perMessageDeflate: false });
    this.http.maxConnections = MAX_SOCKETS;
    this.http.on('upgrade', (req, socket, head) => this.upgrade(req, socket, head));
    this.wss.on('connection', (ws) => this.connected(ws));
    this.radio.on('robot', ({ seq, ...r }) => this.broadcast({ op: 'robot', ...r, motion_seq: seq }));
    this.radio.on('sensor', (s) => this.broadcast({ op: 'sensor', ...s }));
    this.radio.on('link', (l) => {
      this.broadcast({ op: 'link', ...l });
      if (l.state !== 'open') this.run?.pause(`radio link lost: ${l.message ?? l.state}`);
    });
    this.radio.on('garbage', (g: { line: string; error: string; total: number }) => {
      const second = Math.floor(Date.now() / 1000);
      if (second !== this.radioEvents.second) this.radioEvents = { second, count: 0 };
      if (++this.radioEvents.count <= RADIO_EVENTS_PER_S) this.broadcast({ op: 'radio', ...g });
    });
  }

  /** Starts listening and the link; resolves with the URLs (`ws://…/ws`, `http://…/`). */
  async start(): Promise<{ ws: string; http: string }> {
    await new Promise<void>((resolve, reject) => {
      this.http.once('error', reject);
      this.http.listen(this.opts.port, this.opts.host, () => { this.http.off('error', reject); resolve(); });
    });
    const addr = this.http.address();
    const port = typeof addr === 'object' && addr ? addr.port : this.opts.port;
    const host = this.opts.host.includes(':') ? `[${this.opts.host}]` : this.opts.host;
    this.address = { ws: `ws://${host}:${port}/ws`, http: `http://${host}:${port}/` };
    this.heartbeat = setInterval(() => this.beat(), this.opts.heartbeatMs);
    await this.opts.link.start();
    return this.address;
  }

  get urls(): { ws: string; http: string } { return this.address; }

  /** Closes every client (1001), the link and the HTTP server. Motions in flight are not stopped. */
  async close(): Promise<void> {
    if (this.heartbeat) clearInterval(this.heartbeat);
    this.run?.pause('bridge shutting down');
    for (const c of this.clients) c.ws.close(1001, 'server shutting down');
    await this.checker.close();
    this.radio.dispose();
    await this.opts.link.close();
    await new Promise<void>((r) => { this.wss.close(() => r()); });
    this.http.closeAllConnections();
    await new Promise<void>((r) => this.http.close(() => r()));
  }

  private beat(): void {
    for (const c of this.clients) {
      if (!c.alive) { c.ws.terminate(); continue; }
      c.alive = false;
      c.ws.ping();
    }
  }

  private originAllowed(origin: string, host: string | undefined): boolean {
    if (this.opts.allowedOrigins.includes(origin)) return true;
    let u: URL;
    try { u = new URL(origin); } catch { return false; }
    if (u.protocol !== 'http:' && u.protocol !== 'https:') return false;
    return u.host === host || LOCAL_HOSTS.has(u.hostname);
  }

  private tokenOk(req: IncomingMessage, url: URL): boolean {
    const token = this.opts.token;
    if (!token || LOOPBACK.has(req.socket.remoteAddress ?? '')) return true;
    const auth = req.headers.authorization;
    const given = url.searchParams.get('token') ?? (auth?.startsWith('Bearer ') ? auth.slice(7) : '');
    const a = Buffer.from(given);
    const b = Buffer.from(token);
    return a.length === b.length && timingSafeEqual(a, b);
  }

  private upgrade(req: IncomingMessage, socket: Duplex, head: Buffer): void {
    socket.on('error', () => socket.destroy());
    const refuse = (status: number, text: string, body = text) => {
      socket.end(`HTTP/1.1 ${status} ${text}\r\nConnection: close\r\nContent-Type: text/plain\r\nContent-Length: ${Buffer.byteLength(body) + 1}\r\n\r\n${body}\n`);
    };
    let url: URL;
    try { url = new URL(req.url ?? '/', 'http://x'); } catch { refuse(400, 'Bad Request'); return; }
    if (url.pathname !== '/ws') { refuse(404, 'Not Found'); return; }
    const origin = req.headers.origin;
    if (origin !== undefined && !this.originAllowed(origin, req.headers.host)) { refuse(403, 'Forbidden'); return; }
    if (!this.tokenOk(req, url)) { refuse(401, 'Unauthorized'); return; }
    if (this.clients.size >= this.opts.maxConnections) {
      refuse(503, 'Service Unavailable', `too many connections: this bridge serves at most ${this.opts.maxConnections} at once`);
      return;
    }
    this.wss.handleUpgrade(req, socket, head, (ws) => this.wss.emit('connection', ws, req));
  }

  private connected(ws: WebSocket): void {
    const c: Client = {
      ws, greeted: false, alive: true, dropped: 0, checking: null, held: [], heldBytes: 0,
      limiter: this.opts.rateLimit && new RateLimiter(this.opts.rateLimit), closing: null,
    };
    this.clients.add(c);
    ws.on('pong', () => { c.alive = true; });
    // ws answers a client's pings itself; they count against its rate as frames do, or a ping flood
    // would cost the loop as much as a request flood without meeting the limit.
    ws.on('ping', (data) => { if (!c.closing) this.overRate(c, data); });
    // ws reports an oversized or malformed frame here, then closes the socket (1009 / 1002).
    ws.on('error', () => undefined);
    ws.on('close', () => {
      this.clients.delete(c);
      if (c.closing) clearTimeout(c.closing);
      // Nobody is left to answer: drop its check (and the worker's time on it).
      c.checking?.cancel();
      c.checking = null;
      c.held = [];
      c.heldBytes = 0;
    });
    ws.on('message', (data, isBinary) => {
      if (c.closing) return;
      // A listener that throws takes the whole process down (ws calls it from the socket's data event):
      // a bug in reading one frame must cost that frame, not every client and the run in progress.
      try { if (!this.overRate(c, data)) this.message(c, data, isBinary); } catch (err) {
        this.error(c, null, 'internal', err instanceof Error ? err.message.split('\n')[0] : String(err));
      }
    });
    this.send(c, {
      op: 'hello', protocol: BRIDGE_PROTOCOL, version: BRIDGE_VERSION, server: this.opts.name,
      capabilities: ['motion', 'run', 'pause', 'resume', 'estop', 'release', 'status', 'sensor', 'progress', 'hand'],
      limits: { maxMessageBytes: this.opts.maxMessageBytes, maxQueue: this.radio.maxQueue, ...this.opts.rateLimit },
      link: this.radio.link.status(), robots: this.radio.robots(),
    });
  }

  /**
   * True when the frame breaks the client's rate limit: then it gets one `rate_limited` error and a close
   * (1008) naming the limit, its socket is no longer read, and it is ended after CLOSE_GRACE_MS. Reading
   * on until the client answered the close cost as much as the flood: ws parsed every frame the flooder
   * had in flight (1 MiB of requests in the bench) for nothing, and ws waits 30 s for an answer.
   */
  private overRate(c: Client, data: RawData): boolean {
    const length = Buffer.isBuffer(data) ? data.length : Array.isArray(data) ? data.reduce((n, b) => n + b.length, 0) : data.byteLength;
    const broken = c.limiter?.take(length);
    if (!broken) return false;
    this.error(c, null, 'rate_limited', `${broken}: the connection is closed`);
    c.ws.close(1008, `rate limit: ${broken}`);
    c.ws.pause();
    c.closing = setTimeout(() => c.ws.terminate(), CLOSE_GRACE_MS);
    return true;
  }

  private send(c: Client, msg: ServerMessage): void {
    if (c.ws.readyState !== WebSocket.OPEN) return;
    if (c.ws.bufferedAmount > this.opts.maxUnsentBytes) {
      // close() would queue its frame behind the backlog the client does not read; end the socket now.
      c.ws.terminate();
      return;
    }
    c.ws.send(JSON.stringify(msg));
  }

  private error(c: Client, id: RequestId | null, code: ErrorCode, message: string): void {
    this.send(c, { op: 'error', id, code, message });
  }

  /** Sends telemetry to every greeted client, numbered per stream; skipped for a client that lags. */
  private broadcast(body: TelemetryBody): void {
    const seq = (this.streams.get(body.op) ?? 0) + 1;
    this.streams.set(body.op, seq);
    const text = JSON.stringify({ ...body, seq });
    for (const c of this.clients) {
      if (!c.greeted || c.ws.readyState !== WebSocket.OPEN) continue;
      if (c.ws.bufferedAmount > this.opts.telemetryHighWaterBytes) { c.dropped++; continue; }
      c.ws.send(text);
    }
  }

  private message(c: Client, data: RawData, isBinary: boolean): void {
    // binaryType is the default 'nodebuffer', so a message is one Buffer (fragments joined).
    const buf = Buffer.isBuffer(data) ? data : Buffer.concat(Array.isArray(data) ? data : [Buffer.from(data)]);
    if (buf.length > this.opts.maxMessageBytes) { this.error(c, null, 'too_large', `frame of ${buf.length} bytes exceeds ${this.opts.maxMessageBytes}`); return; }
    if (isBinary) { this.error(c, null, 'bad_message', 'binary frames are not part of the protocol; send JSON text'); return; }
    if (buf.length > OFF_LOOP_BYTES) {
      // No hello is this large, and parsing one on the loop would hold it (8 MiB: 100 ms): refused unread.
      if (!c.greeted) { this.error(c, null, 'hello_required', 'send hello with the protocol version first'); return; }
      if (c.checking) this.hold(c, { frame: buf });
      else this.checkFrame(c, buf, null);
      return;
    }
    const parsed = parseClientMessage(buf.toString('utf8'));
    if (!parsed.ok) { this.error(c, parsed.id, parsed.code, parsed.message); return; }
    const msg = parsed.msg;
    if (!c.greeted && msg.op !== 'hello') { this.error(c, msg.id, 'hello_required', 'send hello with the protocol version first'); return; }
    if (c.checking && !AT_ONCE.has(msg.op)) {
      if (msg.op === 'run') { this.error(c, msg.id, 'run_active', 'the plan of an earlier run request on this connection is still being checked'); return; }
      this.hold(c, { msg, frame: buf });
      return;
    }
    this.handle(c, msg, buf);
  }

  /** Keeps a request for after the client's check, or refuses it with `busy` when too much is held. */
  private hold(c: Client, h: Client['held'][number]): void {
    if (c.held.length >= MAX_HELD || c.heldBytes + h.frame.length > this.opts.maxMessageBytes) {
      this.error(c, h.msg?.id ?? null, 'busy', `too many requests wait for the check of an earlier run plan on this connection (${c.held.length})`);
      return;
    }
    c.held.push(h);
    c.heldBytes += h.frame.length;
  }

  /** Answers one request; a bug costs that request, not the server. */
  private handle(c: Client, msg: ClientMessage, frame: Buffer): void {
    try {
      this.dispatch(c, msg, frame);
    } catch (err) {
      this.error(c, msg.id, 'internal', err instanceof Error ? err.message.split('\n')[0] : String(err));
    }
  }

  /** Answers the requests held during a check, in order, until one starts another check. */
  private drain(c: Client): void {
    while (!c.checking && c.held.length) {
      const { msg, frame } = c.held.shift()!;
      c.heldBytes -= frame.length;
      if (msg) this.handle(c, msg, frame);
      else this.checkFrame(c, frame, null);
    }
  }

  private dispatch(c: Client, msg: ClientMessage, frame: Buffer): void {
    const done = (extra: { robot?: string; seq?: number; run?: string } = {}) => this.send(c, { op: 'ack', id: msg.id, stage: 'done', ...extra });
    switch (msg.op) {
      case 'hello':
        if (msg.version !== BRIDGE_VERSION) {
          this.error(c, msg.id, 'version', `this server speaks ${BRIDGE_PROTOCOL} version ${BRIDGE_VERSION}, not ${msg.version}`);
          c.ws.close(4000, 'protocol version');
          return;
        }
        c.greeted = true;
        done();
        return;
      case 'ping': this.send(c, { op: 'pong', id: msg.id, time: Date.now() }); return;
      case 'status':
        this.send(c, { op: 'status', id: msg.id, link: this.radio.link.status(), robots: this.radio.robots(), run: this.run?.status() ?? null, hand: this.hand.status(), garbage: this.radio.garbage });
        return;
      case 'motion': {
        if (this.run?.active && this.run.uses(msg.robot)) { this.error(c, msg.id, 'run_active', `robot ${msg.robot} is executing ${this.run.id}`); return; }
        try { decodeMotion(msg.motion); } catch (e) { this.error(c, msg.id, 'bad_message', `motion: ${(e as Error).message}`); return; }
        const robot = msg.robot;
        // Once the robot accepts it, every client hears of it (`hand` events), so that every view moves the
        // robot; its sender's `accepted` says how long it should take too (older clients follow that).
        let settle: ReturnType<HandMoves['accepted']>['settle'] | null = null;
        void this.radio.send(robot, msg.motion, (stage, seq) => {
          const expected_ms = stage === 'accepted' ? this.radio.expectedMs(msg.motion) : undefined;
          this.send(c, { op: 'ack', id: msg.id, stage, robot, ...(seq ? { seq } : {}), ...(expected_ms !== undefined ? { expected_ms } : {}) });
          if (expected_ms !== undefined && !settle) {
            const h = this.hand.accepted(robot, msg.motion, expected_ms);
            settle = h.settle;
            this.broadcast(h.event);
          }
        })
          .then((r) => {
            if (settle) this.broadcast(settle(r.ok ? { sensors: r.sensors } : { code: r.code, message: r.message }));
            if (r.ok) done({ robot, seq: r.seq }); else this.error(c, msg.id, r.code, r.message);
          });
        return;
      }
      case 'run': this.checkRun(c, msg, frame); return;
      case 'pause':
        if (!this.run?.active) { this.error(c, msg.id, 'no_run', 'no run to pause'); return; }
        this.run.pause('paused by a client');
        done({ run: this.run.id });
        return;
      case 'resume':
        if (!this.run?.active) { this.error(c, msg.id, 'no_run', 'no run to resume'); return; }
        if (this.radio.stopped) { this.error(c, msg.id, 'stopped', 'emergency stop is active; release it first'); return; }
        if (this.radio.link.status().state !== 'open') { this.error(c, msg.id, 'link_down', `radio link is ${this.radio.link.status().state}`); return; }
        this.run.resume();
        done({ run: this.run.id });
        return;
      case 'estop': {
        const written = this.radio.estop();
        this.run?.abort('emergency stop');
        for (const o of this.clients) this.dropCheck(o);
        if (written) done();
        else this.error(c, msg.id, 'link_down', 'radio link is down: the stop is held and sent as soon as it returns');
        return;
      }
      case 'release':
        if (this.radio.release()) done();
        else this.error(c, msg.id, 'link_down', 'radio link is down: released on the bridge only');
        return;
    }
  }

  /**
   * An emergency stop ends a check: its run will not start, whatever the verdict. A large frame whose
   * request id is not known yet is marked, and refused as soon as it is parsed, if it is a run.
   */
  private dropCheck(c: Client): void {
    if (!c.checking) return;
    if (c.checking.id === null) { c.checking.stopped = true; return; }
    const { id, cancel } = c.checking;
    cancel();
    c.checking = null;
    this.error(c, id, 'stopped', 'emergency stop while the plan was being checked; the run will not start');
    this.drain(c);
  }

  /** Refuses a run at once when it cannot start; otherwise has its plan checked off the event loop. */
  private checkRun(c: Client, msg: Extract<ClientMessage, { op: 'run' }>, frame: Buffer): void {
    if (this.runAllowed(c, msg.id)) this.checkFrame(c, frame, msg.id);
  }

  /** Hands `frame` (a run, or any large frame) to the checker; `id` is its request id when already parsed. */
  private checkFrame(c: Client, frame: Buffer, id: RequestId | null): void {
    const cancel = this.checker.check(frame, {
      parsed: (p) => {
        if (!c.checking || !p.ok) return;
        c.checking.id = p.msg.id;
        if (c.checking.stopped) this.dropCheck(c);
      },
      done: (outcome) => {
        const known = c.checking?.id ?? null;
        c.checking = null;
        try {
          this.checked(c, known, frame, outcome);
        } catch (err) {
          this.error(c, known, 'internal', err instanceof Error ? err.message.split('\n')[0] : String(err));
        }
        this.drain(c);
      },
    });
    if (!cancel) { this.error(c, id, 'busy', `${this.checker.pending} frames are being checked; try again when they are done`); return; }
    c.checking = { id, cancel, stopped: false };
  }

  /** Answers a checked frame: its parse error, the request it holds, or its run. */
  private checked(c: Client, id: RequestId | null, frame: Buffer, outcome: CheckOutcome): void {
    if (!outcome.ok) {
      // The thread died before it parsed the frame: parse it here once (rare), so the reply has its id.
      const again = id === null && outcome.frame.length > 0 ? parseClientMessage(Buffer.from(outcome.frame.buffer, outcome.frame.byteOffset, outcome.frame.byteLength).toString('utf8')) : null;
      this.error(c, again ? (again.ok ? again.msg.id : again.id) : id, 'internal', outcome.message);
      return;
    }
    const p = outcome.parsed;
    if (!p.ok) { this.error(c, p.id, p.code, p.message); return; }
    if (p.msg.op !== 'run' || !outcome.read) { this.handle(c, p.msg, frame); return; }
    this.startRun(c, p.msg, outcome.read);
  }

  /** True when a run can start now; otherwise replies with the reason and returns false. */
  private runAllowed(c: Client, id: RequestId): boolean {
    if (this.run?.active) { this.error(c, id, 'run_active', `${this.run.id} is still ${this.run.status().state}`); return false; }
    if (this.radio.stopped) { this.error(c, id, 'stopped', 'emergency stop is active; release it first'); return false; }
    return true;
  }

  /** Starts a checked run, unless (for a run checked while another started, or a stop came) it cannot start now. */
  private startRun(c: Client, msg: RunRequest, plan: PlanRead): void {
    if (!this.runAllowed(c, msg.id)) return;
    if (!plan.ok) { this.error(c, msg.id, 'bad_plan', plan.message); return; }
    const known = new Set(this.radio.robots().map((r) => r.robot));
    const missing = [...plan.robots.keys()].filter((r) => !known.has(r));
    if (missing.length) { this.error(c, msg.id, 'unknown_robot', `robots ${missing.join(', ')} have not answered on the radio`); return; }
    if (this.radio.link.status().state !== 'open') { this.error(c, msg.id, 'link_down', `radio link is ${this.radio.link.status().state}`); return; }
    const id = `run-${++this.runs}`;
    // Its robots go where its plan says: what they were told by hand before no longer says where they are.
    this.hand.runStarted(id, plan.robots.keys());
    const run = new PlanRun(this.radio, plan.robots, {
      run: id, plan: plan.plan, retries: msg.retries ?? this.opts.retries, ...(msg.start ? { start: msg.start } : {}),
      onProgress: (e) => this.broadcast({ op: 'progress', ...e }),
      onStatus: (s) => this.broadcast({ op: 'run', ...s }),
    });
    this.run = run;
    this.send(c, { op: 'ack', id: msg.id, stage: 'queued', run: run.id });
    void run.finished.then((s) => {
      if (s.state === 'done') { this.send(c, { op: 'ack', id: msg.id, stage: 'done', run: run.id }); return; }
      // Name the root cause, not a robot that only waited for it.
      const first = (s.robots.find((r) => r.stoppedAt && r.stoppedAt.code !== 'blocked') ?? s.robots.find((r) => r.stoppedAt))?.stoppedAt;
      this.error(c, msg.id, first?.code ?? 'stopped', `${run.id} ${s.state}: ${s.reason ?? 'stopped'}`);
    });
    run.start();
  }
}
