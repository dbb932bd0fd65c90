/**
 * A binary min-heap of integer ids keyed by a float priority, on typed arrays that grow by doubling and are
 * reused between searches (`clear`). Ties on the key are broken by a second key, larger first (A* prefers
 * the deeper node on equal f: ANCHORS.md measured 5× fewer expansions), then by smaller id, so the pop
 * order is deterministic.
 */
export class IdHeap {
  private ids = new Int32Array(256);
  private keys = new Float64Array(256);
  private ties = new Float64Array(256);
  size = 0;

  clear(): void { this.size = 0; }

  push(id: number, key: number, tie: number): void {
    if (this.size === this.ids.length) this.grow();
    let i = this.size++;
    const { ids, keys, ties } = this;
    while (i > 0) {
      const p = (i - 1) >> 1;
      if (!this.less(key, tie, id, keys[p], ties[p], ids[p])) break;
      ids[i] = ids[p]; keys[i] = keys[p]; ties[i] = ties[p];
      i = p;
    }
    ids[i] = id; keys[i] = key; ties[i] = tie;
  }

  /** The smallest key in the heap; the caller checks `size > 0` first. */
  peekKey(): number { return this.keys[0]; }

  /** Removes and returns the id with the smallest key; the caller checks `size > 0` first. */
  pop(): number {
    const { ids, keys, ties } = this;
    const top = ids[0];
    const n = --this.size;
    if (n > 0) {
      const id = ids[n], key = keys[n], tie = ties[n];
      let i = 0;
      for (;;) {
        let c = 2 * i + 1;
        if (c >= n) break;
        if (c + 1 < n && this.less(keys[c + 1], ties[c + 1], ids[c + 1], keys[c], ties[c], ids[c])) c++;
        if (!this.less(keys[c], ties[c], ids[c], key, tie, id)) break;
        ids[i] = ids[c]; keys[i] = keys[c]; ties[i] = ties[c];
        i = c;
      }
      ids[i] = id; keys[i] = key; ties[i] = tie;
    }
    return top;
  }

  private less(k1: number, t1: number, i1: number, k2: number, t2: number, i2: number): boolean {
    return k1 < k2 || (k1 === k2 && (t1 > t2 || (t1 === t2 && i1 < i2)));
  }

  private grow(): void {
    const n = this.ids.length * 2;
    const ids = new Int32Array(n); ids.set(this.ids); this.ids = ids;
    const keys = new Float64Array(n); keys.set(this.keys); this.keys = keys;
    const ties = new Float64Array(n); ties.set(this.ties); this.ties = ties;
  }
}
