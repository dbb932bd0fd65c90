import type { Command } from 'commander';
import { CliError } from '../errors.ts';
import { numberFlag, type FlagRange } from '../flags.ts';
import { IkError, IkStatus, legIk, MAX_LEG_MM, MAX_TILT_DEG } from '../../core/robot/kinematics.ts';

/** The ranges the solver takes (kinematics.ts): beyond MAX_LEG_MM squares lose all precision. */
const LINK: FlagRange = { min: 0, above: true, max: MAX_LEG_MM, unit: 'mm' };
const COORD: FlagRange = { min: -MAX_LEG_MM, max: MAX_LEG_MM, unit: 'mm' };
/** A tilt beyond a half turn is the same foot angle as one within it: refused rather than wrapped. */
const TILT: FlagRange = { min: -MAX_TILT_DEG, max: MAX_TILT_DEG, unit: 'degrees' };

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
    .option('--tilt <deg>', "foot tilt from normal to the travel plane, -180 to 180 degrees (0 = the paper's θ3 = 540° − θ1 − θ2)", '0')
    .action((opts: { a1: string; a2: string; x: string; y: string; tilt: string }) => {
      const a1 = numberFlag('ik', '--a1', opts.a1, LINK), a2 = numberFlag('ik', '--a2', opts.a2, LINK);
      const x = numberFlag('ik', '--x', opts.x, COORD), y = numberFlag('ik', '--y', opts.y, COORD);
      const tilt = numberFlag('ik', '--tilt', opts.tilt, TILT);
      try {
        process.stdout.write(`${JSON.stringify(legIk(a1, a2, x, y, tilt))}\n`);
      } catch (err) {
        // Bad numbers are usage errors (2); a target the leg cannot reach is a failure (1).
        if (err instanceof IkError) throw new CliError(`ik: ${err.message}`, err.status === IkStatus.BAD_INPUT ? 2 : 1);
        throw err;
      }
    });
}
