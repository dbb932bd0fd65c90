// A process in the middle of writing an output file, for out-file.test.ts: opens FILE (argv[2]) whole,
// prints `writing` once part of it is on disk, and goes on writing until it is stopped.
import { openWhole } from '../../src/cli/out-file.ts';

const out = openWhole('test', process.argv[2]);
out.stream.once('open', () => {
  out.stream.write('x'.repeat(1 << 16), () => process.stdout.write('writing\n'));
  setInterval(() => out.stream.write('y'), 20);
});
