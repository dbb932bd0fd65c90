// The CLI in-process (a process per call costs seconds here), with stdout and stderr captured.
import { vi } from 'vitest';
import { run } from '../src/cli/main.ts';

export interface CliResult { status: number; stdout: string; stderr: string }

/** Runs `latticework ARGS…` in this process and returns its exit code and what it printed. */
export async function cli(...args: string[]): Promise<CliResult> {
  let stdout = '', stderr = '';
  const o = vi.spyOn(process.stdout, 'write').mockImplementation((c) => { stdout += String(c); return true; });
  const e = vi.spyOn(process.stderr, 'write').mockImplementation((c) => { stderr += String(c); return true; });
  try { return { status: await run(args), stdout, stderr }; } finally { o.mockRestore(); e.mockRestore(); }
}
