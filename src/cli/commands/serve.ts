import { statSync } from 'node:fs';
import type { Command } from 'commander';
import { CliError } from '../errors.ts';
import { numberFlag } from '../flags.ts';
import { Bridge } from '../../../server/bridge.ts';
import { listSerialPorts, memoryLinkPair, SerialLink, type LineLink } from '../../../server/link.ts';
import { defaultMotionModel } from '../../../server/motion-model.ts';
import { parseRobotCounts, VirtualRadio } from '../../../server/virtual-robot.ts';

interface ServeFlags {
  serial?: string; baud: string; port: string; virtual?: string; app?: string; host: string; token?: string;
  timeScale: string; ackTimeout: string; retries: string; drop?: string; dup?: string; seatFail: string[]; footOff: string[];
}

/** A fault probability: above 0.9 nothing gets through often enough to test anything. */
function probability(name: string, text: string | undefined): number {
  return text === undefined ? 0 : numberFlag('serve', `--${name}`, text, { min: 0, max: 0.9, why: ' (a probability)' });
}

function int(name: string, text: string, min: number, max: number, unit?: string): number {
  return numberFlag('serve', `--${name}`, text, { min, max, integer: true, unit });
}

const LOOPBACK_HOSTS = new Set(['127.0.0.1', 'localhost', '::1']);

/** `serve`: the bridge between WebSocket clients and the robots' radio (docs/protocol.md). */
export function registerServe(program: Command): void {
  program.command('serve')
    .description('start the bridge server: WebSocket on /ws (and the app over HTTP with --app) <-> serial radio or virtual robots')
    .option('--serial <path>', 'serial device of the radio (reconnects when it vanishes)')
    .option('--baud <n>', 'serial baud rate, 50-4000000', '115200')
    .option('--port <n>', 'TCP port, 0-65535 (0 picks a free one)', '8787')
    .option('--virtual <n>', 'drive N built-in virtual robots R1..RN, 1-99 (default 2 without --serial)')
    .option('--app <dir>', 'serve the built app from DIR on the same port')
    .option('--host <h>', 'interface to listen on', '127.0.0.1')
    .option('--token <t>', 'token required from clients that are not on loopback')
    .option('--time-scale <x>', 'virtual robot speed and expected motion time, 0.0001-100: 1 is real time', '1')
    .option('--ack-timeout <ms>', 'retransmit a radio line not answered within this many ms, 1-60000', '300')
    .option('--retries <n>', 'extra attempts of a faulted plan motion before its robot stops, 0-10', '1')
    .option('--drop <p>', 'virtual robots: probability that a radio line is lost, 0-0.9')
    .option('--dup <p>', 'virtual robots: probability that a radio line arrives twice, 0-0.9')
    .option('--seat-fail <robot:count>', 'virtual robots: the motion of ROBOT after COUNT done never seats (repeatable)', (v: string, all: string[]) => [...all, v], [] as string[])
    .option('--foot-off <robot:count>', 'virtual robots: at the end of the motion of ROBOT after COUNT done, the foot that stayed put reads no contact (repeatable)', (v: string, all: string[]) => [...all, v], [] as string[])
    .action(async (flags: ServeFlags) => {
      if (flags.serial !== undefined && flags.virtual !== undefined) throw new CliError('serve: give --serial or --virtual, not both', 2);
      const faulty = flags.drop !== undefined || flags.dup !== undefined || flags.seatFail.length > 0 || flags.footOff.length > 0;
      if (flags.serial !== undefined && faulty) throw new CliError('serve: --drop, --dup, --seat-fail and --foot-off apply to virtual robots, not to --serial', 2);
      // Every number first, with or without --serial (a mistyped value is a mistake either way), and before
      // anything opens a port or a socket that would keep the process alive after the error.
      const n = flags.virtual === undefined ? 2 : int('virtual', flags.virtual, 1, 99);
      const seatFails = parseRobotCounts('--seat-fail', flags.seatFail, n);
      if (!seatFails.ok) throw new CliError(`serve: ${seatFails.error}`, 2);
      const footOffs = parseRobotCounts('--foot-off', flags.footOff, n);
      if (!footOffs.ok) throw new CliError(`serve: ${footOffs.error}`, 2);
      const baud = int('baud', flags.baud, 50, 4_000_000);
      const port = int('port', flags.port, 0, 65535);
      // Below 1/10 000 a 10 s motion takes under a millisecond, less than the radio's own timers resolve.
      const timeScale = numberFlag('serve', '--time-scale', flags.timeScale, { min: 0.0001, max: 100 });
      const ackTimeoutMs = int('ack-timeout', flags.ackTimeout, 1, 60_000, 'ms');
      const retries = int('retries', flags.retries, 0, 10);
      const drop = probability('drop', flags.drop), dup = probability('dup', flags.dup);
      if (!LOOPBACK_HOSTS.has(flags.host) && !flags.token) throw new CliError(`serve: listening on ${flags.host} needs --token (clients off this machine must present it)`, 2);
      if (flags.app !== undefined && !statSync(flags.app, { throwIfNoEntry: false })?.isDirectory()) {
        throw new CliError(`serve: --app ${flags.app} is not a directory (build the app first: npx vite build)`);
      }
      const model = defaultMotionModel;
      let link: LineLink;
      let robots: VirtualRadio | null = null;
      if (flags.serial !== undefined) {
        link = new SerialLink({ path: flags.serial, baudRate: baud });
      } else {
        const pair = memoryLinkPair(`virtual:${n}`);
        link = pair.host;
        robots = new VirtualRadio(pair.robots, Array.from({ length: n }, (_, i) => `R${i + 1}`), {
          model, timeScale, faults: { drop, dup, seatFail: seatFails.counts, footOff: footOffs.counts },
        });
      }
      const bridge = new Bridge({
        link, host: flags.host, port, appDir: flags.app, token: flags.token, retries,
        radio: { ackTimeoutMs, expectedMs: (m) => model.durationS(m) * 1000 * timeScale },
      });
      bridge.radio.on('link', (s: { state: string; path: string; message?: string }) => {
        process.stderr.write(`serve: radio ${s.path} ${s.state}${s.message ? ` (${s.message})` : ''}\n`);
      });
      let urls: { ws: string; http: string };
      try {
        urls = await bridge.start();
      } catch (err) {
        await bridge.close().catch(() => undefined);
        throw new CliError(`serve: cannot listen on ${flags.host}:${port}: ${err instanceof Error ? err.message : String(err)}`);
      }
      if (flags.serial !== undefined && link.status().state !== 'open') {
        const { ports, error } = await listSerialPorts();
        process.stderr.write(`serve: waiting for ${flags.serial}; ports seen: ${ports.join(' ') || 'none'}${error ? ` (port list failed: ${error.split('\n')[0]})` : ''}\n`);
      }
      process.stdout.write(`${urls.ws}\n`);
      if (flags.app) process.stdout.write(`${urls.http}\n`);
      await new Promise<void>((resolve) => {
        const stop = () => { process.off('SIGINT', stop); process.off('SIGTERM', stop); resolve(); };
        process.on('SIGINT', stop);
        process.on('SIGTERM', stop);
      });
      process.stderr.write('serve: shutting down\n');
      robots?.dispose();
      await bridge.close();
    });
}
