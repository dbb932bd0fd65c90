import type { Planner } from './worker-protocol.ts';

/** Adapts a PlanRequest to the core planner (src/core/plan) and returns its plan file. */
export const planForRequest: Planner = () => {
  throw new Error('the build planner (src/core/plan) is not part of this build yet; load a plan file instead');
};
