import type { Command } from 'commander';
import { CliError } from '../errors.ts';

export function registerIk(program: Command): void {
  program.command('ik')
    .description('ik (not yet available)')
    .allowUnknownOption()
    .action(() => { throw new CliError('ik: not yet available'); });
}
