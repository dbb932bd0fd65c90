// Meshes as STL bytes for the STL tests (stl.test.ts) and the fuzz properties (fuzz.test.ts).

export type V = [number, number, number];
export type Tri = [V, V, V];

/** The 12 triangles of an axis-aligned box, wound outwards. */
export function boxMesh(min: V, max: V): Tri[] {
  const c = (i: number): V => [i & 1 ? max[0] : min[0], i & 2 ? max[1] : min[1], i & 4 ? max[2] : min[2]];
  const quads = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
  return quads.flatMap(([a, b, cc, d]) => [[c(a), c(b), c(cc)], [c(a), c(cc), c(d)]] as Tri[]);
}

/** A UV sphere of radius r at the centre, with `n` segments around and n/2 rings. */
export function sphereMesh(r: number, centre: V, n: number): Tri[] {
  const p = (i: number, j: number): V => {
    const th = (Math.PI * j) / (n / 2), ph = (2 * Math.PI * i) / n;
    return [centre[0] + r * Math.sin(th) * Math.cos(ph), centre[1] + r * Math.sin(th) * Math.sin(ph), centre[2] + r * Math.cos(th)];
  };
  const out: Tri[] = [];
  for (let j = 0; j < n / 2; j++) for (let i = 0; i < n; i++) {
    const a = p(i, j), b = p(i + 1, j), c = p(i + 1, j + 1), d = p(i, j + 1);
    if (j > 0) out.push([a, c, b]);
    if (j < n / 2 - 1) out.push([a, d, c]);
  }
  return out;
}

export function binaryStl(tris: Tri[]): Uint8Array {
  const b = new Uint8Array(84 + 50 * tris.length), v = new DataView(b.buffer);
  b.set(new TextEncoder().encode('binary test mesh'), 0);
  v.setUint32(80, tris.length, true);
  tris.forEach((t, i) => {
    const o = 84 + 50 * i + 12;
    t.forEach((p, k) => p.forEach((x, a) => v.setFloat32(o + 12 * k + 4 * a, x, true)));
  });
  return b;
}

export function asciiStl(tris: Tri[]): Uint8Array {
  const lines = ['solid test'];
  for (const t of tris) {
    lines.push('  facet normal 0 0 0', '    outer loop');
    for (const p of t) lines.push(`      vertex ${p.map((x) => x.toExponential(9)).join(' ')}`);
    lines.push('    endloop', '  endfacet');
  }
  lines.push('endsolid test');
  return new TextEncoder().encode(lines.join('\n'));
}
