import type { Command } from 'commander';
import { CliError } from '../errors.ts';
import { cannotRead } from '../out-file.ts';
import { PLAN_CHUNK_BYTES, streamPlanFile } from '../plan-stream.ts';
import { parsePlanHeader, PlanFileError, type Motion, type PlanHeader } from '../../core/plan/planfile.ts';
import { BlockMinima, ReplayReorder } from '../../core/plan/replay-order.ts';
import { formatProblem, PlanVerifier, replaysAfter, type VerifyResult } from '../../core/plan/verify.ts';

/** What verifying a plan file found, and what it cost. */
export interface FileVerdict extends VerifyResult {
  header: PlanHeader;
  motions: number;
  bytes: number;
  /** 1 when the file was in replay order with its header first, 2 when a second pass had to reorder it. */
  passes: 1 | 2;
  /** Most motions held at once to restore replay order (0 in one pass). */
  peakHeld: number;
}

/**
 * Verifies the plan file at `path` streaming, in memory that does not grow with the number of motions of
 * a single robot. One pass when the motions are in replay order (by t0, as single-robot plans are
 * written) and the header comes first; otherwise a second pass restores replay order (replay-order.ts).
 * Every failure to read the file is a one-line `CliError`. `chunkBytes`: bytes parsed at a time.
 */
export async function verifyPlanFile(path: string, chunkBytes = PLAN_CHUNK_BYTES): Promise<FileVerdict> {
  try {
    const minima = new BlockMinima();
    let v: PlanVerifier | null = null;
    let lastT0 = -Infinity, lastIndex = -1;
    const first = await streamPlanFile(path, {
      onHead: (fields, complete) => { if (complete) v = new PlanVerifier(parsePlanHeader(fields, false)); },
      onMotion: (m, i) => {
        minima.add(m.t0);
        if (v && !replaysAfter(lastT0, lastIndex, m.t0, i)) v = null;
        lastT0 = m.t0; lastIndex = i;
        v?.motion(m, i);
      },
    }, { chunkBytes });
    const header = parsePlanHeader(first.header);
    const done = (r: VerifyResult, passes: 1 | 2, peakHeld: number): FileVerdict =>
      ({ ...r, header, motions: first.motions, bytes: first.bytes, passes, peakHeld });
    if (v) return done((v as PlanVerifier).finish(header.stats), 1, 0);
    const again = new PlanVerifier(header);
    const reorder = new ReplayReorder<Motion>(minima.suffix(), (m, i) => again.motion(m, i));
    await streamPlanFile(path, { onMotion: (m, i) => reorder.push(m, i) }, { validate: false, chunkBytes });
    reorder.end();
    return done(again.finish(header.stats), 2, reorder.peakHeld);
  } catch (e) {
    if (e instanceof PlanFileError) throw new CliError(`verify: ${path}: ${e.message}`);
    throw cannotRead('verify', path, e);
  }
}

export function registerVerify(program: Command): void {
  program.command('verify')
    .description('check a plan file against every validity rule of contracts/plan.md; exit 0 valid, 1 invalid (every problem on stdout)')
    .argument('<plan>', 'plan file (latticework/plan JSON, read streaming: any size)')
    .action(async (path: string) => {
      const { ok, problems, total, header, motions } = await verifyPlanFile(path);
      if (ok) {
        const n = header.robots.length;
        process.stdout.write(`valid: ${motions} motion${motions === 1 ? '' : 's'}, ${n} robot${n === 1 ? '' : 's'}, makespan ${header.stats.makespan_s} s\n`);
        return;
      }
      process.stdout.write(problems.map(formatProblem).join('\n') + '\n');
      const listed = total > problems.length ? `, ${problems.length - 1} listed` : '';
      throw new CliError(`verify: ${path}: invalid plan, ${total} problem${total === 1 ? '' : 's'}${listed} (first: ${formatProblem(problems[0])})`);
    });
}
