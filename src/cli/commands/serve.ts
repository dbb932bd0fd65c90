import type { Command } from 'commander';
import { CliError } from '../errors.ts';

export function registerServe(program: Command): void {
  program.command('serve')
    .description('serve (not yet available)')
    .allowUnknownOption()
    .action(() => { throw new CliError('serve: not yet available'); });
}
