import { readFileSync, statSync } from 'node:fs';
import type { Command } from 'commander';
import { CliError } from '../errors.ts';
import { parsePlan, PlanFileError } from '../../core/plan/planfile.ts';
import { formatProblem, verifyPlan } from '../../core/plan/verify.ts';

/** Largest plan file read into memory (V8's string limit is about 512 MiB). */
const MAX_PLAN_BYTES = 500 * 1024 * 1024;

/** Reads and parses a plan file; every failure is a one-line `CliError`. */
export function readPlanFile(path: string): ReturnType<typeof parsePlan> {
  let size: number;
  try { size = statSync(path).size; } catch { throw new CliError(`cannot read ${path}: no such file`); }
  if (size > MAX_PLAN_BYTES) throw new CliError(`${path}: ${(size / 2 ** 20).toFixed(0)} MiB is over the ${MAX_PLAN_BYTES / 2 ** 20} MiB a plan file may have here`);
  try { return parsePlan(readFileSync(path, 'utf8')); } catch (e) {
    if (e instanceof PlanFileError) throw new CliError(`${path}: ${e.message}`);
    throw new CliError(`cannot read ${path}: ${(e as Error).message.split('\n')[0]}`);
  }
}

export function registerVerify(program: Command): void {
  program.command('verify')
    .description('check a plan file against every validity rule of contracts/plan.md; exit 0 valid, 1 invalid (every problem on stdout)')
    .argument('<plan>', 'plan file (latticework/plan JSON)')
    .action((path: string) => {
      const plan = readPlanFile(path);
      const { ok, problems } = verifyPlan(plan);
      if (ok) {
        process.stdout.write(`valid: ${plan.motions.length} motions, ${plan.robots.length} robots, makespan ${plan.stats.makespan_s} s\n`);
        return;
      }
      process.stdout.write(problems.map(formatProblem).join('\n') + '\n');
      throw new CliError(`${path}: invalid plan, ${problems.length} problem${problems.length === 1 ? '' : 's'} (first: ${formatProblem(problems[0])})`);
    });
}
