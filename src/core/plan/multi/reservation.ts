/**
 * The central reservation table of multi-robot scheduling (DESIGN.md §2.5): which robot (or a placed
 * voxel) fills which cell over which span of time.
 *
 * Cells are integer keys (a grid index, or any id ≥ 0 such as a station's resource id). Each cell holds its
 * reservations as half-open intervals [t0, t1) in seconds, sorted by t0; `t1` may be `Infinity` (a robot
 * parked at the end of its known plan, or a voxel that stays forever). Two intervals of different owners
 * on one cell never overlap: touching ends ([0,10) then [10,20)) is allowed, as in contracts/plan.md where
 * a robot that finishes a motion at t leaves its old cells at t.
 *
 * Storage is one flat Float64Array per cell of (t0, t1, owner) triples, grown by doubling, so queries touch
 * contiguous memory and no objects are allocated per reservation.
 */
export const VOXEL_OWNER = -1;

export class ReservationTable {
  private readonly data: (Float64Array | undefined)[] = [];
  private readonly len: Int32Array;
  /**
   * Per cell, the end of its last reservation (the latest end: they are sorted and disjoint), −Infinity
   * for none: most cells a search asks about hold nothing after its start, and this answers them from
   * one flat array instead of the cell's own array (a search's safe-interval lookups were cache misses).
   */
  private readonly lastEnd: Float64Array;
  /** Per owner (robot), the cells it holds up to Infinity, so a new plan can release them in O(cells). */
  private readonly open = new Map<number, number[]>();

  /** `cellCount` is the number of distinct cell keys (0 ≤ key < cellCount). */
  constructor(readonly cellCount: number) {
    this.len = new Int32Array(cellCount);
    this.lastEnd = new Float64Array(cellCount).fill(-Infinity);
  }

  /** Number of reservations on a cell. */
  count(cell: number): number { return this.len[cell] / 3; }

  /**
   * Reserves [t0, t1) of `cell` for `owner`. Throws if it overlaps another owner's reservation (a bug in a
   * planner, never an input error). Adjacent or overlapping intervals of the same owner are merged.
   */
  reserve(cell: number, t0: number, t1: number, owner: number): void {
    if (!(t1 > t0)) return;
    this.insert(cell, t0, t1, owner);
    this.sync(cell);
  }

  private insert(cell: number, t0: number, t1: number, owner: number): void {
    let arr = this.data[cell];
    let n = this.len[cell];
    if (!arr) { arr = new Float64Array(12); this.data[cell] = arr; }
    // Find the insertion point: first interval with start > t0.
    let i = n;
    while (i > 0 && arr[i - 3] > t0) i -= 3;
    // Merge with the previous interval when it is ours and touches.
    if (i > 0 && arr[i - 1] === owner && arr[i - 2] >= t0) {
      if (t1 > arr[i - 2]) {
        if (i < n && arr[i] < t1 && arr[i + 2] !== owner) this.fail(cell, t0, t1, owner, arr[i + 2], arr[i], arr[i + 1]);
        arr[i - 2] = t1;
        if (t1 === Infinity) this.markOpen(owner, cell);
      }
      return;
    }
    if (i > 0 && arr[i - 2] > t0) this.fail(cell, t0, t1, owner, arr[i - 1], arr[i - 3], arr[i - 2]);
    if (i < n && arr[i] < t1) {
      if (arr[i + 2] === owner) { // extend the next interval of ours backwards
        arr[i] = t0;
        if (t1 > arr[i + 1]) arr[i + 1] = t1;
        if (t1 === Infinity) this.markOpen(owner, cell);
        return;
      }
      this.fail(cell, t0, t1, owner, arr[i + 2], arr[i], arr[i + 1]);
    }
    if (n + 3 > arr.length) {
      const grown = new Float64Array(arr.length * 2);
      grown.set(arr);
      arr = grown; this.data[cell] = arr;
    }
    arr.copyWithin(i + 3, i, n);
    arr[i] = t0; arr[i + 1] = t1; arr[i + 2] = owner;
    this.len[cell] = n + 3;
    if (t1 === Infinity) this.markOpen(owner, cell);
  }

  /** True when no owner other than `self` holds any instant of [t0, t1) of `cell`. */
  isFree(cell: number, t0: number, t1: number, self = -2): boolean {
    if (this.lastEnd[cell] <= t0) return true;
    const arr = this.data[cell];
    const n = this.len[cell];
    for (let i = n - 3; i >= 0; i -= 3) {
      if (arr![i + 1] <= t0) break; // sorted and disjoint: every earlier interval ends before this one
      if (arr![i] < t1 && arr![i + 2] !== self) return false;
    }
    return true;
  }

  /**
   * Earliest start ≥ `t` of a span of `durS` seconds during which nobody but `self` holds `cell`
   * (Infinity when the cell is held forever from some time on before such a span opens).
   */
  earliestFree(cell: number, t: number, durS: number, self = -2): number {
    if (this.lastEnd[cell] <= t) return t;
    const arr = this.data[cell]!;
    const n = this.len[cell];
    let start = t;
    // The first reservation that ends after t, by bisection (sorted by start and disjoint, so also by
    // end): a station's resource holds one pick per voxel it supplied, tens of thousands at 50³.
    let lo = 0, hi = n / 3;
    while (lo < hi) { const mid = (lo + hi) >> 1; if (arr[3 * mid + 1] <= t) lo = mid + 1; else hi = mid; }
    for (let i = 3 * lo; i < n; i += 3) {
      if (arr[i + 2] === self || arr[i + 1] <= start) continue;
      if (arr[i] >= start + durS) break;
      start = arr[i + 1];
      if (start === Infinity) return Infinity;
    }
    return start;
  }

  /**
   * Ends every open (Infinity) reservation of `owner` at time `t` (or removes it when it starts at or after
   * `t`): a parked robot that is about to get a new plan gives up its hold from `t` on.
   */
  release(owner: number, t: number): void {
    const cells = this.open.get(owner);
    if (!cells) return;
    for (const cell of cells) {
      const arr = this.data[cell]!;
      const n = this.len[cell];
      for (let i = n - 3; i >= 0; i -= 3) {
        if (arr[i + 2] !== owner || arr[i + 1] !== Infinity) continue;
        if (arr[i] >= t) { arr.copyWithin(i, i + 3, n); this.len[cell] = n - 3; } else arr[i + 1] = t;
        break;
      }
      this.sync(cell);
    }
    this.open.delete(owner);
  }

  /**
   * Writes into `out` the free spans of the union of `cells` for anyone but `self` that end after `from`,
   * as (start, end) pairs sorted by start; returns the number of pairs. The last end may be Infinity.
   * `out` must hold 2 × (1 + total reservations of the cells) numbers; `scratch` the same.
   */
  freeIntervals(cells: ArrayLike<number>, cellCount: number, from: number, self: number, out: Float64Array, scratch: Float64Array): number {
    // Gather the busy spans of all cells that end after `from`, then sort by start and sweep.
    let m = 0;
    for (let c = 0; c < cellCount; c++) {
      const cell = cells[c];
      if (this.lastEnd[cell] <= from) continue;
      const arr = this.data[cell]!;
      const n = this.len[cell];
      for (let i = n - 3; i >= 0; i -= 3) {
        if (arr[i + 1] <= from) break;
        if (arr[i + 2] === self) continue;
        scratch[m++] = arr[i]; scratch[m++] = arr[i + 1];
      }
    }
    // Insertion sort by start: a pose has two to four cells with a handful of spans each.
    for (let i = 2; i < m; i += 2) {
      const s = scratch[i], e = scratch[i + 1];
      let j = i - 2;
      while (j >= 0 && scratch[j] > s) { scratch[j + 2] = scratch[j]; scratch[j + 3] = scratch[j + 1]; j -= 2; }
      scratch[j + 2] = s; scratch[j + 3] = e;
    }
    let k = 0, cursor = -Infinity;
    for (let i = 0; i < m; i += 2) {
      const s = scratch[i], e = scratch[i + 1];
      if (s > cursor && s > from) { out[k++] = cursor; out[k++] = s; }
      if (e > cursor) cursor = e;
      if (cursor === Infinity) return k / 2;
    }
    out[k++] = cursor; out[k++] = Infinity;
    return k / 2;
  }

  /**
   * Drops every reservation that ends at or before `t`: no query about times from `t` on sees them, so
   * when nobody plans before `t` any more the answers stay the same and the table holds only what is
   * still ahead (a cell's storage shrinks when a quarter of it is left in use).
   */
  prune(t: number): void {
    for (let cell = 0; cell < this.cellCount; cell++) {
      if (this.lastEnd[cell] === -Infinity) continue;
      let arr = this.data[cell]!;
      const n = this.len[cell];
      let drop = 0;
      while (drop < n && arr[drop + 1] <= t) drop += 3;
      if (drop === 0) continue;
      if (4 * (n - drop) <= arr.length && arr.length > 12) {
        const kept = new Float64Array(Math.max(12, 2 * (n - drop)));
        kept.set(arr.subarray(drop, n));
        arr = kept; this.data[cell] = arr;
      } else arr.copyWithin(0, drop, n);
      this.len[cell] = n - drop;
      this.sync(cell);
    }
  }

  private sync(cell: number): void {
    const n = this.len[cell];
    this.lastEnd[cell] = n > 0 ? this.data[cell]![n - 2] : -Infinity;
  }

  private markOpen(owner: number, cell: number): void {
    if (owner === VOXEL_OWNER) return;
    let list = this.open.get(owner);
    if (!list) { list = []; this.open.set(owner, list); }
    if (!list.includes(cell)) list.push(cell);
  }

  private fail(cell: number, t0: number, t1: number, owner: number, other: number, o0: number, o1: number): never {
    throw new Error(`reservation conflict on cell ${cell}: owner ${owner} [${t0}, ${t1}) overlaps owner ${other} [${o0}, ${o1})`);
  }
}
