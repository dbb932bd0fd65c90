// A WebSocket client in its own process, as a browser is to the bridge: greets the bridge at URL, sends the
// text frame in FILE (masked, as every client's frames are), prints the first reply to its request id (read
// from the frame) as one JSON line, and exits. Its own costs (reading, masking 8 MiB) stay off the test's
// thread, where the bridge runs.
import { readFileSync } from 'node:fs';
import WebSocket from 'ws';

const [url, file] = process.argv.slice(2);
const frame = readFileSync(file);
const id = JSON.parse(frame.toString('utf8')).id;
const ws = new WebSocket(url);
ws.on('error', (e) => { process.stderr.write(`send-frame: ${e.message}\n`); process.exit(1); });
ws.on('message', (data) => {
  const m = JSON.parse(data.toString());
  if (m.op === 'hello') ws.send(JSON.stringify({ op: 'hello', id: 'hello', version: 1 }));
  else if (m.id === 'hello') ws.send(frame, { binary: false });
  else if (m.id === id) { process.stdout.write(`${JSON.stringify(m)}\n`); ws.close(); }
});
ws.on('close', () => process.exit(0));
