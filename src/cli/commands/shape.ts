import type { Command } from 'commander';
import { CliError } from '../errors.ts';

export function registerShape(program: Command): void {
  program.command('shape')
    .description('shape (not yet available)')
    .allowUnknownOption()
    .action(() => { throw new CliError('shape: not yet available'); });
}
