// The pool's worker thread for split.test.ts's failure test: the shipped worker (src/cli/study/worker.ts)
// whose region jobs for stations S2–S4 fail for real, each its own way: S2's job lists a target cell
// twice, so the real planner throws inside the job (the worker replies with the error); S3's thread dies
// of an uncaught error; S4's thread exits with code 3. Every other job is the shipped worker's.
import { parentPort } from 'node:worker_threads';
import { register } from 'tsx/esm/api';
register();
const { answer } = await import('../../src/cli/study/worker.ts');
parentPort.on('message', (job) => {
  const station = job.kind === 'region' ? job.job.stations[0].id : '';
  if (station === 'S3') setImmediate(() => { throw new Error(`test crash of region ${job.job.region}`); });
  else if (station === 'S4') process.exit(3);
  else if (station === 'S2') answer({ ...job, job: { ...job.job, target: [...job.job.target, job.job.target[0]] } });
  else answer(job);
});
