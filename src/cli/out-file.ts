/**
 * Output files written whole or not at all. A plan can take minutes to make and gigabytes to write: a
 * failure part-way (a full disk, a file size limit, a killed process) must not leave half a plan over
 * the one that was there, and a place that cannot be written must be found before the work, not after.
 *
 * A regular file (or a new one) is written to a temporary file beside it, `.NAME.PID.partial`, renamed
 * over NAME only when complete and removed on failure, on SIGINT, SIGTERM or SIGHUP (the process then
 * dies of the signal as it would have) and on exit. An existing file keeps its permission bits (the
 * temporary file never has more while it is written); a read-only one is refused, not replaced. A
 * symbolic link is written through: the temporary file goes beside the file it resolves to, which is
 * replaced, and the link stays; a link to nothing is refused (the file would appear wherever it points).
 * Anything else that exists (/dev/stdout, /dev/null, a FIFO, or a link to one) is written directly: it
 * cannot be replaced and holds nothing to lose. A directory, or a link to one, is refused.
 */
import { accessSync, chmodSync, closeSync, constants, createWriteStream, fstatSync, lstatSync, openSync, readSync, readlinkSync, realpathSync, renameSync, statSync, unlinkSync, writeFileSync, type WriteStream } from 'node:fs';
import { basename, dirname, join } from 'node:path';
import { finished } from 'node:stream/promises';
import { CliError } from './errors.ts';
import { printable } from '../core/schema-issue.ts';

/**
 * One line for a file-system error writing `path`, naming `path` (not the temporary file beside it) and
 * keeping the error code (ENOENT, ENOSPC…) that scripts and searches look for.
 */
export function fileProblem(e: unknown, path: string): string {
  const err = e as NodeJS.ErrnoException;
  const text: Record<string, string> = {
    ENOENT: `no such directory ${dirname(path)}`, ENOTDIR: `${dirname(path)} is not a directory`, EACCES: 'permission denied',
    EPERM: 'operation not permitted', EROFS: 'read-only file system', ENOSPC: 'no space left on device', EFBIG: 'file too large', EDQUOT: 'disk quota exceeded',
  };
  if (err.code && text[err.code]) return `${err.code}: ${text[err.code]}`;
  return (e instanceof Error ? e.message : String(e)).split('\n')[0];
}

/** The one-line failure of reading input file `path` (a structure, a plan): `CMD: cannot read PATH: why`. */
export function cannotRead(cmd: string, path: string, e: unknown): CliError {
  const code = (e as NodeJS.ErrnoException).code;
  const why = code === 'ENOENT' ? 'no such file' : code === 'EISDIR' ? 'it is a directory' : (e instanceof Error ? e.message : String(e)).split('\n')[0];
  return new CliError(`${cmd}: cannot read ${path}: ${why}`);
}

/**
 * The bytes of input file `path`, refusing one larger than `maxBytes` (`why` says where the limit comes
 * from) without reading it: at once for a regular file, by its size; after maxBytes for anything else.
 * readFileSync of a link to /dev/zero (or a device, a FIFO fed without end) read until memory ran out:
 * `shape zero.json` held 8.6 GB after two minutes.
 */
export function readInputFile(cmd: string, path: string, maxBytes: number, why: string): Buffer {
  const tooLarge = (what: string) => new CliError(`${cmd}: ${path} ${what} the ${maxBytes} bytes read ${why}`);
  let fd: number;
  try { fd = openSync(path, 'r'); } catch (e) { throw cannotRead(cmd, path, e); }
  try {
    const st = fstatSync(fd);
    if (st.isDirectory()) throw cannotRead(cmd, path, Object.assign(new Error('is a directory'), { code: 'EISDIR' }));
    if (st.isFile() && st.size > maxBytes) throw tooLarge(`is ${st.size} bytes, more than`);
    const chunks: Buffer[] = [];
    let total = 0;
    for (;;) {
      const chunk = Buffer.allocUnsafe(Math.min(1 << 20, maxBytes + 1 - total));
      const n = readSync(fd, chunk, 0, chunk.length, null);
      if (n === 0) break;
      chunks.push(chunk.subarray(0, n));
      total += n;
      if (total > maxBytes) throw tooLarge('gives more than');
    }
    return Buffer.concat(chunks, total);
  } catch (e) {
    throw e instanceof CliError ? e : cannotRead(cmd, path, e);
  } finally { closeSync(fd); }
}

/** The one-line failure of writing `path`, and why. */
const cannotWrite = (cmd: string, path: string, why: string) => new CliError(`${cmd}: cannot write ${path}: ${why}`);

/**
 * Where the data for `path` goes: `direct` (written in place), or a temporary file `temp` renamed over
 * `dest` (the file a link resolves to, else `path`) and given `mode` (an existing file's permission bits).
 */
interface Target { direct: boolean; temp: string; dest: string; mode?: number }

function target(cmd: string, path: string): Target {
  const refuse = (why: string) => cannotWrite(cmd, path, why);
  let dest = path, st;
  try {
    st = statSync(path, { throwIfNoEntry: false });
    const link = lstatSync(path, { throwIfNoEntry: false })?.isSymbolicLink() ?? false;
    if (link && !st) throw refuse(`it is a symbolic link to ${printable(readlinkSync(path))}, which does not exist`);
    if (st?.isFile()) {
      // Only a regular file's link is resolved: /dev/stdout's leads to a pipe with no path.
      if (link) dest = realpathSync(path);
      if ((st.mode & 0o222) === 0) throw refuse(`it is read-only (mode ${(st.mode & 0o777).toString(8).padStart(4, '0')}); make it writable to replace it`);
      accessSync(dest, constants.W_OK);
    }
  } catch (e) { throw e instanceof CliError ? e : refuse(fileProblem(e, path)); }
  if (st?.isDirectory()) throw refuse('it is a directory');
  if (st !== undefined && !st.isFile()) return { direct: true, temp: path, dest: path };
  return { direct: false, temp: join(dirname(dest), `.${basename(dest)}.${process.pid}.partial`), dest, mode: st ? st.mode & 0o777 : undefined };
}

/**
 * Temporary files being written, removed if the process is stopped by a signal or exits first. The
 * handlers are there only while one is (a handler defers the signal to the event loop, which a long
 * synchronous plan would hold for minutes), and go one turn of the loop after the last one, so a signal
 * that came during a synchronous write is still handled (it would be lost with no handler).
 */
const partials = new Set<string>();
const STOP_SIGNALS = ['SIGINT', 'SIGTERM', 'SIGHUP'] as const;
let watching = false;
function removePartials(): void {
  for (const f of partials) try { unlinkSync(f); } catch { /* gone */ }
  partials.clear();
}
function onSignal(sig: NodeJS.Signals): void {
  removePartials();
  unwatch();
  // Die of the signal as the process would have without the handler, unless someone else handles it.
  if (process.listenerCount(sig) === 0) process.kill(process.pid, sig);
}
function unwatch(): void {
  if (!watching) return;
  watching = false;
  for (const sig of STOP_SIGNALS) process.off(sig, onSignal);
  process.off('exit', removePartials);
}
function track(temp: string): void {
  if (!watching) {
    watching = true;
    for (const sig of STOP_SIGNALS) process.on(sig, onSignal);
    process.on('exit', removePartials);
  }
  partials.add(temp);
}
/**
 * Removes `temp` if it is there and stops tracking it; the handlers go with the last one, one turn of the
 * loop later, or at once with `now`, for a caller that runs long synchronous work next (planning) which
 * the handlers would make deaf to Ctrl-C. A signal that came during its few system calls is then lost
 * (Ctrl-C again stops the planning), never a file left behind.
 */
function drop(temp: string, now = false): void {
  try { unlinkSync(temp); } catch { /* never created, or renamed */ }
  partials.delete(temp);
  if (partials.size > 0) return;
  if (now) unwatch();
  else setImmediate(() => { if (partials.size === 0) unwatch(); });
}

/**
 * Checks, before any work, that `path` can be written (see the module comment): not a directory, not a
 * read-only file, not a link to nothing, and a file can be created beside the file it names. Throws a
 * one-line CliError (exit 1) naming the path otherwise; leaves nothing behind.
 */
export function checkWritable(cmd: string, path: string): void {
  const { direct, temp } = target(cmd, path);
  if (direct) return;
  track(temp);
  try { closeSync(openSync(temp, 'wx')); } catch (e) {
    throw cannotWrite(cmd, path, fileProblem(e, path));
  } finally { drop(temp, true); }
}

/** Writes `data` to `path` whole or not at all (see the module comment); failures are one-line CliErrors. */
export function writeFileWhole(cmd: string, path: string, data: string | Uint8Array): void {
  const t = target(cmd, path);
  if (!t.direct) track(t.temp);
  try {
    writeFileSync(t.temp, data, { mode: t.mode });
    if (!t.direct) place(t);
  } catch (e) {
    throw cannotWrite(cmd, path, fileProblem(e, path));
  } finally { if (!t.direct) drop(t.temp); }
}

/** Puts a complete temporary file in place: the old file's permission bits (the umask took some at creation), then the rename. */
function place(t: Target): void {
  if (t.mode !== undefined) chmodSync(t.temp, t.mode);
  renameSync(t.temp, t.dest);
}

/** A stream to `path` that replaces it only on `commit`; `abort` (or a failed commit) removes the partial file. */
export interface OutStream {
  readonly stream: WriteStream;
  /** Ends the stream and, once every byte is written, puts the file in place. */
  commit(): Promise<void>;
  /** Drops what was written (no-op after a commit). */
  abort(): void;
}

/** Opens `path` for writing whole or not at all. An error opening it surfaces on the stream. */
export function openWhole(cmd: string, path: string): OutStream {
  const t = target(cmd, path);
  if (!t.direct) track(t.temp);
  const stream = createWriteStream(t.temp, { mode: t.mode });
  let settled = false;
  const abort = (): void => {
    if (settled) return;
    settled = true;
    stream.destroy();
    if (!t.direct) drop(t.temp);
  };
  return {
    stream,
    abort,
    commit: async () => {
      stream.end();
      try { await finished(stream); } catch (e) { abort(); throw cannotWrite(cmd, path, fileProblem(e, path)); }
      if (settled) return;
      settled = true;
      if (t.direct) return;
      try { place(t); } catch (e) {
        throw cannotWrite(cmd, path, fileProblem(e, path));
      } finally { drop(t.temp); }
    },
  };
}
