import { readdirSync, readFileSync, statSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';

// src/core runs in Node, the browser and a worker: it may import only itself and pure libraries.
// `from 'x'`, side-effect `import 'x'` and dynamic `import('x')`, with subpaths (`fs/promises`, `three/addons/…`).
const FORBIDDEN = /(?:from\s*|import\s*\(?\s*)['"](three|ws|serialport|@serialport|node:[^'"]+|fs|path|os|child_process|worker_threads|url)(?:[\/'"])/;
const DOM = /\b(?:document|window|localStorage|navigator)\.[A-Za-z]/;
const OUTWARD = /(?:from\s*|import\s*\(?\s*)['"](?:\.\.\/)+(?:app|cli|io|server)\//;

function sources(dir: string): string[] {
  return readdirSync(dir).flatMap((name) => {
    const p = join(dir, name);
    return statSync(p).isDirectory() ? sources(p) : p.endsWith('.ts') ? [p] : [];
  });
}

describe('src/core', () => {
  it('imports no three, DOM, node:*, ws or serialport, and nothing from the adapters', () => {
    const offenders: string[] = [];
    for (const file of sources('src/core')) {
      readFileSync(file, 'utf8').split('\n').forEach((line, i) => {
        const t = line.trim();
        if (t.startsWith('//') || t.startsWith('*') || t.startsWith('/*')) return;
        if (FORBIDDEN.test(line) || DOM.test(line) || OUTWARD.test(line)) offenders.push(`${file}:${i + 1}: ${line.trim()}`);
      });
    }
    expect(offenders).toEqual([]);
  });

  it('the purity rule itself catches a forbidden import', () => {
    expect(FORBIDDEN.test(`import { Mesh } from 'three';`)).toBe(true);
    expect(FORBIDDEN.test(`import { readFile } from 'node:fs';`)).toBe(true);
    expect(OUTWARD.test(`import { x } from '../../app/viewer.ts';`)).toBe(true);
    expect(FORBIDDEN.test(`import { VoxelGrid } from './grid.ts';`)).toBe(false);
    expect(FORBIDDEN.test(`import 'ws';`)).toBe(true);
    expect(FORBIDDEN.test(`import { readFile } from 'fs/promises';`)).toBe(true);
    expect(FORBIDDEN.test(`const m = await import('three/addons/x.js');`)).toBe(true);
    expect(FORBIDDEN.test(`import { x } from './three-ish.ts';`)).toBe(false);
    expect(OUTWARD.test(`await import('../../server/bridge.ts')`)).toBe(true);
    expect(DOM.test('const el = document.createElement("div");')).toBe(true);
    expect(DOM.test('a structure file or document. The message')).toBe(false);
  });
});
