// A hostile client in its own process (bench/bridge-flood.bench.ts): greets the bridge at URL, then sends
// status requests as fast as its socket takes them (reading the replies), and when the bridge closes it,
// connects again at once, until killed. Every second it prints {frames, replies, connections, refused}.
import WebSocket from 'ws';

const [url] = process.argv.slice(2);
const counts = { frames: 0, replies: 0, connections: 0, refused: 0 };
setInterval(() => process.stdout.write(`${JSON.stringify(counts)}\n`), 1000);

function connect() {
  const ws = new WebSocket(url);
  let greeted = false;
  const pump = () => {
    // Up to 1 MiB in flight, as fast as the bridge reads, without growing this process without end;
    // 1000 frames a turn, so that the replies and the counts are read too.
    for (let i = 0; i < 1000 && ws.readyState === WebSocket.OPEN && ws.bufferedAmount < 1 << 20; i++) {
      ws.send(`{"op":"status","id":${counts.frames++}}`);
    }
    if (ws.readyState === WebSocket.OPEN) setImmediate(pump);
  };
  ws.on('unexpected-response', (_req, res) => { counts.refused++; res.resume(); ws.terminate(); });
  ws.on('error', () => undefined);
  ws.on('message', (data) => {
    counts.replies++;
    if (!greeted && data.toString().includes('"op":"hello"')) {
      greeted = true;
      counts.connections++;
      ws.send(JSON.stringify({ op: 'hello', id: 'hello', version: 1 }));
      pump();
    }
  });
  ws.on('close', () => setImmediate(connect));
}
connect();
