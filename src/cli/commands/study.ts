import type { Command } from 'commander';
import { CliError } from '../errors.ts';

export function registerStudy(program: Command): void {
  program.command('study')
    .description('study (not yet available)')
    .allowUnknownOption()
    .action(() => { throw new CliError('study: not yet available'); });
}
