/**
 * Restoring replay order (by `t0`, ties in file order: `replaysAfter` in verify.ts) to the motions of a
 * plan file read front to back, without holding every motion.
 *
 * The contract fixes no order of `motions`: a single-robot plan is written in time order, a multi-robot
 * one in planning order, where a robot planned later may move earlier. A reader in two passes fixes it:
 * pass 1 records the smallest `t0` of each block of `REPLAY_BLOCK` motions (`BlockMinima`, 8 bytes per
 * block); pass 2 (`ReplayReorder`) keeps motions in a heap and, at the end of each block, lets out every
 * motion whose `t0` is at most the smallest `t0` still to come in the file: no later motion can precede
 * it. The heap holds the motions that wait for earlier ones further on in the file, which for planning
 * order is about what the robots do within one planning window; a file in reverse time order would hold
 * all of them.
 */
import { IdHeap } from './heap.ts';

/** Motions per block of the pass-1 minima. */
export const REPLAY_BLOCK = 4096;

/** Pass 1: the smallest `t0` of each block of `REPLAY_BLOCK` motions in file order. */
export class BlockMinima {
  private mins = new Float64Array(64);
  /** Motions added so far. */
  count = 0;

  /** Adds the next motion's start time (s). */
  add(t0: number): void {
    const b = Math.floor(this.count / REPLAY_BLOCK);
    if (b === this.mins.length) {
      const grown = new Float64Array(2 * b);
      grown.set(this.mins);
      this.mins = grown;
    }
    if (this.count % REPLAY_BLOCK === 0 || t0 < this.mins[b]) this.mins[b] = t0;
    this.count++;
  }

  /** Suffix minima: entry b is the smallest `t0` of blocks b and after; the entry after the last block is Infinity. */
  suffix(): Float64Array {
    const n = Math.ceil(this.count / REPLAY_BLOCK);
    const s = new Float64Array(n + 1);
    s[n] = Infinity;
    for (let b = n - 1; b >= 0; b--) s[b] = Math.min(this.mins[b], s[b + 1]);
    return s;
  }
}

/**
 * Pass 2: takes the same motions in file order (`push` with indices 0, 1, 2, …) and hands them to `emit`
 * in replay order. `suffix` is pass 1's `BlockMinima.suffix()`.
 */
export class ReplayReorder<T extends { t0: number }> {
  private readonly heap = new IdHeap();
  private readonly held = new Map<number, T>();
  /** The most motions held at once (the memory this file's order costs). */
  peakHeld = 0;

  constructor(private readonly suffix: Float64Array, private readonly emit: (m: T, index: number) => void) {}

  /** Adds motion `index` (file order, counting from 0). */
  push(m: T, index: number): void {
    this.heap.push(index, m.t0, 0);
    this.held.set(index, m);
    if (this.held.size > this.peakHeld) this.peakHeld = this.held.size;
    if ((index + 1) % REPLAY_BLOCK === 0) this.release(this.suffix[(index + 1) / REPLAY_BLOCK]);
  }

  /** Emits every motion still held (after the last one has been pushed). */
  end(): void { this.release(Infinity); }

  /** Emits, in replay order, the held motions with t0 ≤ `upTo` (s): later file blocks start no earlier. */
  private release(upTo: number): void {
    const { heap, held } = this;
    while (heap.size > 0 && heap.peekKey() <= upTo) {
      const i = heap.pop();
      const m = held.get(i)!;
      held.delete(i);
      this.emit(m, i);
    }
  }
}
