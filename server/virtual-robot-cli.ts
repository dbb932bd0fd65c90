/**
 * Standalone virtual robots on the far end of a serial line, so the real serial path can be tested:
 *   tsx server/virtual-robot-cli.ts --serial /dev/pts/N --robots 2 --drop 0.1 --dup 0.05 --log run.jsonl
 * (faults: --seat-fail ROBOT:COUNT, --foot-off ROBOT:COUNT, --slow MS, --seed N)
 * Robots R1..RN answer on one line; the port is reopened when it vanishes (robot state survives, as a
 * powered robot's would). `--log` appends one JSON line per finished motion attempt (ExecutedMotion).
 * Prints `ready` on stdout once the port is first open. Stops on SIGINT/SIGTERM.
 */
import { appendFileSync } from 'node:fs';
import { parseArgs } from 'node:util';
import { SerialLink } from './link.ts';
import { defaultMotionModel } from './motion-model.ts';
import { parseRobotCounts, VirtualRadio, type VirtualFaults } from './virtual-robot.ts';

function fail(message: string): never {
  process.stderr.write(`virtual-robot: ${message}\n`);
  process.exit(2);
}

/** A flag's number in [min, max] (a whole number when `whole`), `fallback` when absent; exits 2 otherwise. */
function num(name: string, text: string | undefined, fallback: number, min: number, max: number, whole = false): number {
  if (text === undefined) return fallback;
  const n = Number(text);
  if (!Number.isFinite(n) || n < min || n > max || (whole && !Number.isInteger(n))) {
    fail(`--${name} must be a ${whole ? 'whole number' : 'number'} from ${min} to ${max}, not ${JSON.stringify(text)}`);
  }
  return n;
}

let args;
try {
  args = parseArgs({
    options: {
      serial: { type: 'string' }, baud: { type: 'string' }, robots: { type: 'string' },
      drop: { type: 'string' }, dup: { type: 'string' }, slow: { type: 'string' }, seed: { type: 'string' },
      'time-scale': { type: 'string' }, 'seat-fail': { type: 'string', multiple: true }, 'foot-off': { type: 'string', multiple: true }, log: { type: 'string' },
    },
    strict: true,
  }).values;
} catch (err) {
  fail(err instanceof Error ? err.message : String(err));
}
if (!args.serial) fail('--serial PATH is required');
const count = num('robots', args.robots, 1, 1, 99, true);
// --seat-fail R1:5 makes the 6th motion of R1 (after 5 completed) fail to seat on every attempt.
const seatFails = parseRobotCounts('--seat-fail', args['seat-fail'] ?? [], count);
if (!seatFails.ok) fail(seatFails.error);
// --foot-off R1:5: at the end of that motion the foot that stayed put reads no contact (the motion is done).
const footOffs = parseRobotCounts('--foot-off', args['foot-off'] ?? [], count);
if (!footOffs.ok) fail(footOffs.error);
const faults: VirtualFaults = {
  drop: num('drop', args.drop, 0, 0, 0.9), dup: num('dup', args.dup, 0, 0, 0.9),
  slowMs: num('slow', args.slow, 0, 0, 10_000), seed: num('seed', args.seed, 1, 0, 2 ** 32 - 1, true), seatFail: seatFails.counts, footOff: footOffs.counts,
};
const log = args.log;
const link = new SerialLink({ path: args.serial, baudRate: num('baud', args.baud, 115200, 50, 4_000_000, true), maxBackoffMs: 200 });
const radio = new VirtualRadio(link, Array.from({ length: count }, (_, i) => `R${i + 1}`), {
  model: defaultMotionModel,
  timeScale: num('time-scale', args['time-scale'], 1, 1e-6, 100),
  faults,
  ...(log ? { onExecuted: (e) => appendFileSync(log, `${JSON.stringify(e)}\n`) } : {}),
});
let booted = false;
link.on('status', (s) => {
  process.stderr.write(`virtual-robot: ${s.path} ${s.state}${s.message ? ` (${s.message})` : ''}\n`);
  if (s.state === 'open' && !booted) {
    booted = true;
    radio.boot();
    process.stdout.write('ready\n');
  }
});
await link.start();
const stop = () => { radio.dispose(); void link.close().then(() => process.exit(0)); };
process.on('SIGINT', stop);
process.on('SIGTERM', stop);
