import type { Command } from 'commander';
import { CliError } from '../errors.ts';

export function registerVerify(program: Command): void {
  program.command('verify')
    .description('verify (not yet available)')
    .allowUnknownOption()
    .action(() => { throw new CliError('verify: not yet available'); });
}
