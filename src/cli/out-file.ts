/**
 * Output files written whole or not at all. A plan can take minutes to make and gigabytes to write: a
 * failure part-way (a full disk, a file size limit, a killed process) must not leave half a plan over
 * the one that was there, and a place that cannot be written must be found before the work, not after.
 *
 * A regular file (or a new one) is written to a temporary file beside it, `.NAME.PID.partial`, renamed
 * over NAME only when complete and removed on failure. Anything else that exists (/dev/stdout, /dev/null,
 * a FIFO) is written directly: it cannot be replaced and holds nothing to lose.
 */
import { closeSync, createWriteStream, openSync, renameSync, statSync, unlinkSync, writeFileSync, type WriteStream } from 'node:fs';
import { basename, dirname, join } from 'node:path';
import { finished } from 'node:stream/promises';
import { CliError } from './errors.ts';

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

/** Where the data goes for `path`: a temporary file to rename, or the path itself. */
function target(cmd: string, path: string): { direct: boolean; temp: string } {
  let st;
  try { st = statSync(path, { throwIfNoEntry: false }); } catch (e) { throw new CliError(`${cmd}: cannot write ${path}: ${fileProblem(e, path)}`); }
  if (st?.isDirectory()) throw new CliError(`${cmd}: cannot write ${path}: it is a directory`);
  const direct = st !== undefined && !st.isFile();
  return { direct, temp: direct ? path : join(dirname(path), `.${basename(path)}.${process.pid}.partial`) };
}

/**
 * Checks, before any work, that `path` can be written: it is not a directory and a file can be created
 * beside it. Throws a one-line CliError (exit 1) naming the path otherwise; leaves nothing behind.
 */
export function checkWritable(cmd: string, path: string): void {
  const { direct, temp } = target(cmd, path);
  if (direct) return;
  try { closeSync(openSync(temp, 'wx')); unlinkSync(temp); } catch (e) {
    throw new CliError(`${cmd}: cannot write ${path}: ${fileProblem(e, path)}`);
  }
}

/** Writes `data` to `path` whole or not at all (see the module comment); failures are one-line CliErrors. */
export function writeFileWhole(cmd: string, path: string, data: string | Uint8Array): void {
  const { direct, temp } = target(cmd, path);
  try {
    writeFileSync(temp, data);
    if (!direct) renameSync(temp, path);
  } catch (e) {
    if (!direct) try { unlinkSync(temp); } catch { /* never created */ }
    throw new CliError(`${cmd}: cannot write ${path}: ${fileProblem(e, path)}`);
  }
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
  const { direct, temp } = target(cmd, path);
  const stream = createWriteStream(temp);
  let settled = false;
  const abort = (): void => {
    if (settled) return;
    settled = true;
    stream.destroy();
    if (!direct) try { unlinkSync(temp); } catch { /* never created */ }
  };
  return {
    stream,
    abort,
    commit: async () => {
      stream.end();
      try { await finished(stream); } catch (e) { abort(); throw new CliError(`${cmd}: cannot write ${path}: ${fileProblem(e, path)}`); }
      if (settled) return;
      settled = true;
      if (!direct) {
        try { renameSync(temp, path); } catch (e) {
          try { unlinkSync(temp); } catch { /* gone */ }
          throw new CliError(`${cmd}: cannot write ${path}: ${fileProblem(e, path)}`);
        }
      }
    },
  };
}
