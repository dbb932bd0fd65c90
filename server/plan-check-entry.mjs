// Worker bootstrap: worker threads do not inherit tsx's loader, so register it here, then load the
// TypeScript worker (the same trick as bin/latticework.js).
import { register } from 'tsx/esm/api';
register();
await import('./plan-check-worker.ts');
