import { statSync } from 'node:fs';
import type { Command } from 'commander';
import { CliError } from '../errors.ts';
import { Bridge } from '../../../server/bridge.ts';
import { listSerialPorts, memoryLinkPair, SerialLink, type LineLink } from '../../../server/link.ts';
import { defaultMotionModel } from '../../../server/motion-model.ts';
import { parseSeatFail, VirtualRadio } from '../../../server/virtual-robot.ts';

interface ServeFlags {
  serial?: string; baud: string; port: string; virtual?: string; app?: string; host: string; token?: string;
  timeScale: string; ackTimeout: string; retries: string; drop?: string; dup?: string; seatFail: string[];
}

function probability(name: string, text: string | undefined): number {
  if (text === undefined) return 0;
  const p = Number(text);
  if (!(p >= 0 && p <= 0.9)) throw new CliError(`serve: --${name} must be a probability from 0 to 0.9, not ${JSON.stringify(text)}`, 2);
  return p;
}

function int(name: string, text: string, min: number, max: number): number {
  const n = Number(text);
  if (!Number.isInteger(n) || n < min || n > max) throw new CliError(`serve: --${name} must be an integer from ${min} to ${max}, not ${JSON.stringify(text)}`, 2);
  return n;
}

const LOOPBACK_HOSTS = new Set(['127.0.0.1', 'localhost', '::1']);

/** `serve`: the bridge between WebSocket clients and the robots' radio (docs/protocol.md). */
export function registerServe(program: Command): void {
  program.command('serve')
    .description('start the bridge server: WebSocket on /ws (and the app over HTTP with --app) <-> serial radio or virtual robots')
    .option('--serial <path>', 'serial device of the radio (reconnects when it vanishes)')
    .option('--baud <n>', 'serial baud rate', '115200')
    .option('--port <n>', 'TCP port (0 picks a free one)', '8787')
    .option('--virtual <n>', 'drive N built-in virtual robots R1..RN (default 2 without --serial)')
    .option('--app <dir>', 'serve the built app from DIR on the same port')
    .option('--host <h>', 'interface to listen on', '127.0.0.1')
    .option('--token <t>', 'token required from clients that are not on loopback')
    .option('--time-scale <x>', 'virtual robot speed and expected motion time: 1 is real time', '1')
    .option('--ack-timeout <ms>', 'retransmit a radio line not answered within this many ms', '300')
    .option('--retries <n>', 'extra attempts of a faulted plan motion before its robot stops', '1')
    .option('--drop <p>', 'virtual robots: probability that a radio line is lost')
    .option('--dup <p>', 'virtual robots: probability that a radio line arrives twice')
    .option('--seat-fail <robot:count>', 'virtual robots: the motion of ROBOT after COUNT done never seats (repeatable)', (v: string, all: string[]) => [...all, v], [] as string[])
    .action(async (flags: ServeFlags) => {
      if (flags.serial !== undefined && flags.virtual !== undefined) throw new CliError('serve: give --serial or --virtual, not both', 2);
      const faulty = flags.drop !== undefined || flags.dup !== undefined || flags.seatFail.length > 0;
      if (flags.serial !== undefined && faulty) throw new CliError('serve: --drop, --dup and --seat-fail apply to virtual robots, not to --serial', 2);
      const n = flags.virtual === undefined ? 2 : int('virtual', flags.virtual, 1, 99);
      const seatFails = parseSeatFail(flags.seatFail, n);
      if (!seatFails.ok) throw new CliError(`serve: ${seatFails.error}`, 2);
      if (!LOOPBACK_HOSTS.has(flags.host) && !flags.token) throw new CliError(`serve: listening on ${flags.host} needs --token (clients off this machine must present it)`, 2);
      if (flags.app !== undefined && !statSync(flags.app, { throwIfNoEntry: false })?.isDirectory()) {
        throw new CliError(`serve: --app ${flags.app} is not a directory (build the app first: npx vite build)`);
      }
      // Checked with or without --serial: a mistyped value is a mistake either way, not something to ignore.
      const baud = int('baud', flags.baud, 50, 4_000_000);
      const port = int('port', flags.port, 0, 65535);
      const timeScale = Number(flags.timeScale);
      if (!(timeScale > 0 && timeScale <= 100)) throw new CliError(`serve: --time-scale must be a number in (0, 100], not ${JSON.stringify(flags.timeScale)}`, 2);
      const model = defaultMotionModel;
      let link: LineLink;
      let robots: VirtualRadio | null = null;
      if (flags.serial !== undefined) {
        link = new SerialLink({ path: flags.serial, baudRate: baud });
      } else {
        const pair = memoryLinkPair(`virtual:${n}`);
        link = pair.host;
        robots = new VirtualRadio(pair.robots, Array.from({ length: n }, (_, i) => `R${i + 1}`), {
          model, timeScale, faults: { drop: probability('drop', flags.drop), dup: probability('dup', flags.dup), seatFail: seatFails.seatFail },
        });
      }
      const bridge = new Bridge({
        link, host: flags.host, port, appDir: flags.app, token: flags.token, retries: int('retries', flags.retries, 0, 10),
        radio: { ackTimeoutMs: int('ack-timeout', flags.ackTimeout, 1, 60_000), expectedMs: (m) => model.durationS(m) * 1000 * timeScale },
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
