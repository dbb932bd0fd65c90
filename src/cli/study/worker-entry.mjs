// Worker bootstrap: worker threads do not inherit tsx's loader, so register it here, then load the
// TypeScript worker (the same trick as bin/latticework.js) and give it the pool's jobs.
import { parentPort } from 'node:worker_threads';
import { register } from 'tsx/esm/api';
register();
const { answer } = await import('./worker.ts');
parentPort.on('message', answer);
