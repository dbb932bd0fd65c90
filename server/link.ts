/**
 * Line transports for the radio protocol: a serial port (the real radio, or one end of a PTY pair)
 * that reconnects when it vanishes, and an in-memory pair for built-in virtual robots.
 */
import { EventEmitter } from 'node:events';
import { realpathSync } from 'node:fs';
import { SerialPort } from 'serialport';
import { ReadlineParser } from '@serialport/parser-readline';
import type { TransformCallback } from 'node:stream';
import { MAX_LINE_CHARS } from '../src/core/protocol/radio.ts';
import type { LinkStatus } from '../src/core/protocol/messages.ts';

/** A bidirectional line transport. Lines are given and delivered without their newline. */
export interface LineLink {
  /** Current state; `write` only succeeds while `open`. */
  status(): LinkStatus;
  /** Writes one line; returns false, writing nothing, when the link is not open. */
  write(line: string): boolean;
  on(event: 'line', cb: (line: string) => void): this;
  on(event: 'status', cb: (status: LinkStatus) => void): this;
  off(event: 'line', cb: (line: string) => void): this;
  off(event: 'status', cb: (status: LinkStatus) => void): this;
  /** Opens the link (and keeps reopening it); resolves once the first attempt has finished. */
  start(): Promise<void>;
  /** Closes for good: no more reconnects or events. */
  close(): Promise<void>;
}

/**
 * ReadlineParser that drops an over-long partial line instead of buffering garbage without bound:
 * a radio that never sends a newline must not grow memory.
 */
class BoundedReadlineParser extends ReadlineParser {
  override _transform(chunk: Buffer, encoding: BufferEncoding, cb: TransformCallback): void {
    super._transform(chunk, encoding, (err) => {
      if (this.buffer.length > MAX_LINE_CHARS * 2) {
        this.buffer = Buffer.alloc(0);
        this.emit('overflow');
      }
      cb(err);
    });
  }
}

/** Options of a serial link. Times are in ms. */
export interface SerialLinkOptions {
  path: string;
  baudRate?: number;
  /** First reconnect delay; doubles on each failure up to `maxBackoffMs`. */
  backoffMs?: number;
  maxBackoffMs?: number;
  /**
   * How often the open port's path is checked to still name the device that was opened (0: never). A
   * PTY or USB adapter can vanish without the open descriptor ever reporting it (an idle reader of a
   * PTY whose other side closed may get no hang-up event), or come back under the same name as a new
   * device; either way the link reconnects.
   */
  watchMs?: number;
}

/** The device a path names now (symlinks followed), or null when it names nothing. */
function deviceOf(path: string): string | null {
  try { return realpathSync(path); } catch { return null; }
}

/**
 * A serial port framed into lines with serialport's ReadlineParser. When the port vanishes
 * (`close` with `err.disconnected`, or a failed open) it reports `reconnecting` and retries with
 * exponential backoff until `close()`; while not open every write is refused.
 */
export class SerialLink extends EventEmitter implements LineLink {
  private port: SerialPort | null = null;
  private current: LinkStatus;
  private closed = false;
  private timer: NodeJS.Timeout | null = null;
  private watch: NodeJS.Timeout | null = null;
  private delay: number;
  private readonly opts: Required<SerialLinkOptions>;

  constructor(opts: SerialLinkOptions) {
    super();
    this.opts = { baudRate: 115200, backoffMs: 50, maxBackoffMs: 1000, watchMs: 250, ...opts };
    this.delay = this.opts.backoffMs;
    this.current = { state: 'closed', path: opts.path };
  }

  status(): LinkStatus { return this.current; }

  private setStatus(s: LinkStatus): void {
    this.current = s;
    this.emit('status', s);
  }

  start(): Promise<void> { return this.attempt(); }

  private attempt(): Promise<void> {
    this.timer = null;
    if (this.closed) return Promise.resolve();
    return new Promise((resolve) => {
      const port = new SerialPort({ path: this.opts.path, baudRate: this.opts.baudRate, autoOpen: false });
      port.open((err) => {
        if (err) {
          this.retry(`cannot open ${this.opts.path}: ${err.message}`);
          resolve();
          return;
        }
        if (this.closed) { port.close(() => undefined); resolve(); return; }
        this.port = port;
        this.delay = this.opts.backoffMs;
        const parser = port.pipe(new BoundedReadlineParser({ delimiter: '\n', encoding: 'latin1' }));
        parser.on('data', (line: string) => this.emit('line', line));
        parser.on('overflow', () => this.emit('line', '<overlong line dropped>'));
        // serialport emits `error` before `close` for a failed read or write; `close` decides.
        port.on('error', () => undefined);
        port.on('close', (e?: Error & { disconnected?: boolean }) => {
          if (this.port !== port) return;
          this.port = null;
          this.stopWatch();
          if (!this.closed) this.retry(`${this.opts.path} ${e?.disconnected ? 'disconnected' : 'closed'}${e ? `: ${e.message}` : ''}`);
        });
        this.startWatch(port, deviceOf(this.opts.path));
        this.setStatus({ state: 'open', path: this.opts.path });
        resolve();
      });
    });
  }

  private startWatch(port: SerialPort, device: string | null): void {
    if (this.opts.watchMs <= 0 || device === null) return;
    this.watch = setInterval(() => {
      const now = deviceOf(this.opts.path);
      if (now === device || this.port !== port) return;
      this.stopWatch();
      this.port = null;
      port.close(() => undefined);
      if (!this.closed) this.retry(`${this.opts.path} ${now === null ? 'vanished' : `now names another device (${now})`}`);
    }, this.opts.watchMs);
    this.watch.unref();
  }

  private stopWatch(): void {
    if (this.watch) clearInterval(this.watch);
    this.watch = null;
  }

  private retry(message: string): void {
    if (this.closed) return;
    // Report a change, not every failed attempt of a device that stays away.
    if (this.current.state !== 'reconnecting' || this.current.message !== message) {
      this.setStatus({ state: 'reconnecting', path: this.opts.path, message });
    }
    this.timer = setTimeout(() => void this.attempt(), this.delay);
    this.delay = Math.min(this.delay * 2, this.opts.maxBackoffMs);
  }

  write(line: string): boolean {
    const port = this.port;
    if (!port || !port.isOpen || this.current.state !== 'open') return false;
    port.write(`${line}\n`, 'latin1');
    return true;
  }

  async close(): Promise<void> {
    this.closed = true;
    if (this.timer) clearTimeout(this.timer);
    this.stopWatch();
    const port = this.port;
    this.port = null;
    if (port?.isOpen) await new Promise<void>((r) => port.close(() => r()));
    this.current = { state: 'closed', path: this.opts.path };
  }
}

/** One end of an in-memory link; lines written on one end arrive (asynchronously) at the other. */
class MemoryEnd extends EventEmitter implements LineLink {
  peer: MemoryEnd | null = null;
  private open = true;
  constructor(private readonly path: string) { super(); }
  status(): LinkStatus { return { state: this.open ? 'open' : 'closed', path: this.path }; }
  write(line: string): boolean {
    const peer = this.peer;
    if (!this.open || !peer?.open) return false;
    // Asynchronous like a real port, so a reply never re-enters the sender's handler.
    setImmediate(() => { if (peer.open) peer.emit('line', line); });
    return true;
  }
  start(): Promise<void> { return Promise.resolve(); }
  async close(): Promise<void> { this.open = false; }
}

/** A connected pair of in-memory links: `host` for the bridge, `robots` for virtual robots. */
export function memoryLinkPair(path = 'virtual'): { host: LineLink; robots: LineLink } {
  const a = new MemoryEnd(path);
  const b = new MemoryEnd(path);
  a.peer = b;
  b.peer = a;
  return { host: a, robots: b };
}

/**
 * Lists serial ports. `SerialPort.list()` shells out to udevadm, which fails in containers without
 * udev: then this returns an empty list and the reason instead of throwing.
 */
export async function listSerialPorts(): Promise<{ ports: string[]; error?: string }> {
  try {
    return { ports: (await SerialPort.list()).map((p) => p.path) };
  } catch (err) {
    return { ports: [], error: err instanceof Error ? err.message : String(err) };
  }
}
