// `npm run bench`: runs every bench/*.bench.ts in turn; `npm run bench NAME` runs NAME.bench.ts alone when it exists
// (`bench app` must not also run app-large and app-supports), else every bench whose name contains NAME.
// Each file exports `default async function (): Promise<void>` and prints its own figures.
import { readdirSync } from 'node:fs';
import { cpus } from 'node:os';
import { pathToFileURL } from 'node:url';
import { join } from 'node:path';

const dir = new URL('.', import.meta.url).pathname;
const filter = process.argv[2] ?? '';
const all = readdirSync(dir).filter((f) => f.endsWith('.bench.ts')).sort();
const exact = all.filter((f) => f === `${filter}.bench.ts`);
const files = exact.length > 0 ? exact : all.filter((f) => f.includes(filter));
if (files.length === 0) {
  // A mistyped name would otherwise run nothing and exit 0, as if the figures were there.
  console.error(`bench: no bench/*.bench.ts name contains ${JSON.stringify(filter)}; the benches: ${all.map((f) => f.replace('.bench.ts', '')).join(', ')}`);
  process.exit(1);
}
console.log(`latticework bench on ${cpus().length} × ${cpus()[0]?.model ?? 'unknown CPU'}, Node ${process.version}`);
for (const f of files) {
  console.log(`\n## ${f}`);
  const mod = await import(pathToFileURL(join(dir, f)).href);
  await mod.default();
}
