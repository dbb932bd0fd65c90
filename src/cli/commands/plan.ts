import type { Command } from 'commander';
import { CliError } from '../errors.ts';

export function registerPlan(program: Command): void {
  program.command('plan')
    .description('plan (not yet available)')
    .allowUnknownOption()
    .action(() => { throw new CliError('plan: not yet available'); });
}
