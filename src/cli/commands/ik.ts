import type { Command } from 'commander';
import { CliError } from '../errors.ts';
import { IkError, IkStatus, legIk } from '../../core/robot/kinematics.ts';

/** A finite decimal number from a flag (not hex, not Infinity), or a usage error (exit 2) naming the flag. */
function num(flag: string, value: string): number {
  const v = /^\s*[+-]?(\d+\.?\d*|\.\d+)(e[+-]?\d+)?\s*$/i.test(value) ? Number(value) : NaN;
  if (!Number.isFinite(v)) throw new CliError(`ik: --${flag} must be a number, got ${JSON.stringify(value)}`, 2);
  return v;
}

/**
 * `latticework ik --a1 MM --a2 MM --x MM --y MM [--tilt DEG]` (contracts/plan.md): solves the planar leg for
 * an ankle target relative to the hip and prints the joint angles (paper convention, docs/robot.md) and the
 * joint positions as JSON. An unreachable target is one line on stderr and exit 1; bad flags exit 2.
 */
export function registerIk(program: Command): void {
  program.command('ik')
    .description('solve the two-link leg for an ankle target (x, y) mm relative to the hip; prints JSON angles and joint positions')
    .requiredOption('--a1 <mm>', 'hip → knee link length, mm')
    .requiredOption('--a2 <mm>', 'knee → ankle link length, mm')
    .requiredOption('--x <mm>', 'ankle target along the leg plane x axis (towards the other leg), mm')
    .requiredOption('--y <mm>', 'ankle target along the body up axis, mm (negative: below the hip)')
    .option('--tilt <deg>', "foot tilt from normal to the travel plane, degrees (0 = the paper's θ3 = 540° − θ1 − θ2)", '0')
    .action((opts: { a1: string; a2: string; x: string; y: string; tilt: string }) => {
      const a1 = num('a1', opts.a1), a2 = num('a2', opts.a2), x = num('x', opts.x), y = num('y', opts.y), tilt = num('tilt', opts.tilt);
      if (a1 <= 0 || a2 <= 0) throw new CliError(`ik: link lengths must be positive, got --a1 ${a1} --a2 ${a2}`, 2);
      try {
        process.stdout.write(`${JSON.stringify(legIk(a1, a2, x, y, tilt))}\n`);
      } catch (err) {
        // Bad numbers are usage errors (2); a target the leg cannot reach is a failure (1).
        if (err instanceof IkError) throw new CliError(`ik: ${err.message}`, err.status === IkStatus.BAD_INPUT ? 2 : 1);
        throw err;
      }
    });
}
