import { Command, CommanderError } from 'commander';
import { CliError } from './errors.ts';

type Register = (program: Command) => void;

/**
 * The commands, in help order, each loaded when it is needed: a command's module brings its whole
 * stack (the planners, the bridge, vega), and loading all of them took `serve` a second or more to
 * start, many seconds under load.
 */
const COMMANDS: Record<string, () => Promise<Register>> = {
  shape: async () => (await import('./commands/shape.ts')).registerShape,
  plan: async () => (await import('./commands/plan.ts')).registerPlan,
  verify: async () => (await import('./commands/verify.ts')).registerVerify,
  ik: async () => (await import('./commands/ik.ts')).registerIk,
  study: async () => (await import('./commands/study.ts')).registerStudy,
  serve: async () => (await import('./commands/serve.ts')).registerServe,
};

/**
 * Builds the `latticework` command line (contracts/plan.md). Each command lives in commands/; with
 * `only` (a command's name) just that one is loaded, else all of them (for the help and for a name
 * that is none of them, which commander answers with the closest).
 */
export async function buildProgram(only?: string): Promise<Command> {
  const program = new Command('latticework')
    .description('Design discrete cellular structures; plan, simulate and drive their robotic assembly.')
    .showHelpAfterError('(run with --help for usage)')
    .exitOverride();
  const names = only !== undefined && Object.hasOwn(COMMANDS, only) ? [only] : Object.keys(COMMANDS);
  for (const register of await Promise.all(names.map((n) => COMMANDS[n]()))) register(program);
  for (const cmd of program.commands) {
    cmd.exitOverride();
    refuseConflictingRepeats(cmd);
  }
  return program;
}

/**
 * Commander keeps the last of a repeated option; a flag given twice with different values
 * (`--robots 2 … --robots 3`) is more likely a slip than a choice, so it is a usage error naming both.
 * Options that collect their repeats (a default that is a list) are left alone.
 */
function refuseConflictingRepeats(cmd: Command): void {
  for (const opt of cmd.options) {
    if (opt.variadic || Array.isArray(opt.defaultValue)) continue;
    let first: { value: unknown } | null = null;
    cmd.on(`option:${opt.name()}`, (value: unknown) => {
      if (first && first.value !== value) {
        throw new CliError(`${cmd.name()}: ${opt.long} given twice (${JSON.stringify(first.value)}, then ${JSON.stringify(value)}); give it once`, 2);
      }
      first ??= { value };
    });
  }
}

/** Runs the CLI and returns the exit code; every failure is one line on stderr. */
export async function run(argv: string[]): Promise<number> {
  try {
    await (await buildProgram(argv[0])).parseAsync(argv, { from: 'user' });
    return 0;
  } catch (err) {
    if (err instanceof CommanderError) {
      // commander already printed its message (help, version or a usage error).
      return err.exitCode === 0 ? 0 : 2;
    }
    if (err instanceof CliError) {
      process.stderr.write(`latticework: ${err.message}\n`);
      return err.exitCode;
    }
    const msg = err instanceof Error ? err.message : String(err);
    process.stderr.write(`latticework: internal error: ${msg.split('\n')[0]}\n`);
    return 1;
  }
}

const isMain = process.argv[1] && /(?:main\.ts|latticework(?:\.js)?)$/.test(process.argv[1]);
if (isMain) {
  // A reader that goes away (`| head`) ends the output quietly, as Unix tools do, for every command
  // (plan's sink also stops writing there), keeping an exit code already decided (verify's 1 for an
  // invalid plan); without a listener Node throws EPIPE with a stack trace.
  process.stdout.on('error', (e: NodeJS.ErrnoException) => {
    if (e.code !== 'EPIPE') process.stderr.write(`latticework: cannot write stdout: ${e.message.split('\n')[0]}\n`);
    process.exit(e.code === 'EPIPE' ? Number(process.exitCode ?? 0) : 1);
  });
  const code = await run(process.argv.slice(2));
  // Long-running commands (serve) keep the process alive themselves; others end here.
  if (code !== 0) process.exitCode = code;
}
