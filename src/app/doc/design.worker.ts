// The design worker: f-rep evaluation, structure files and supports, off the page's main thread (design-jobs.ts).
import { resultBuffers, runDesignJob, type FromDesignWorker, type ToDesignWorker } from './design-jobs.ts';

const scope = self as unknown as { postMessage(m: FromDesignWorker, transfer?: Transferable[]): void; onmessage: ((e: MessageEvent<ToDesignWorker>) => void) | null };
scope.onmessage = (e) => {
  const { id, job } = e.data;
  let result: FromDesignWorker['result'];
  try { result = runDesignJob(job); } catch (err) { result = { ok: false, error: `design worker: ${(err as Error).message.split('\n')[0]}` }; }
  scope.postMessage({ id, result }, resultBuffers(result));
};
