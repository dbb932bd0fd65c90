// The planning worker: the same core planning code as the CLI, off the page's main thread.
import { createWorkerHandler, type FromWorker } from './worker-protocol.ts';
import { planForRequest } from './planner.ts';

const scope = self as unknown as { postMessage(m: FromWorker): void; onmessage: ((e: MessageEvent) => void) | null };
const handle = createWorkerHandler(planForRequest, (m) => scope.postMessage(m));
scope.onmessage = (e) => handle(e.data);
