/**
 * A binary min-heap of (int32 value, float64 key) pairs on growable typed arrays: no per-item
 * objects, no allocation once grown. Equal keys pop in no particular order, so callers that need
 * determinism fold their tie-break into the key (it is exact up to 2^53).
 */
export class TypedHeap {
  private keys: Float64Array;
  private vals: Int32Array;
  length = 0;

  constructor(capacity = 1024) {
    this.keys = new Float64Array(capacity);
    this.vals = new Int32Array(capacity);
  }

  clear(): void { this.length = 0; }

  push(value: number, key: number): void {
    if (this.length === this.keys.length) {
      const k = new Float64Array(this.length * 2); k.set(this.keys); this.keys = k;
      const v = new Int32Array(this.length * 2); v.set(this.vals); this.vals = v;
    }
    const keys = this.keys, vals = this.vals;
    let i = this.length++;
    while (i > 0) {
      const p = (i - 1) >> 1;
      if (keys[p] <= key) break;
      keys[i] = keys[p]; vals[i] = vals[p]; i = p;
    }
    keys[i] = key; vals[i] = value;
  }

  /** Key of the smallest item; undefined behaviour on an empty heap (check `length`). */
  peekKey(): number { return this.keys[0]; }

  /** Removes and returns the value with the smallest key; the heap must not be empty. */
  pop(): number {
    const keys = this.keys, vals = this.vals;
    const top = vals[0];
    const n = --this.length;
    if (n > 0) {
      const key = keys[n], val = vals[n];
      let i = 0;
      for (;;) {
        let c = 2 * i + 1;
        if (c >= n) break;
        if (c + 1 < n && keys[c + 1] < keys[c]) c++;
        if (keys[c] >= key) break;
        keys[i] = keys[c]; vals[i] = vals[c]; i = c;
      }
      keys[i] = key; vals[i] = val;
    }
    return top;
  }
}
