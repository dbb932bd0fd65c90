/** Tiny DOM helpers so panels read as structure, not as createElement noise. */
export function h<K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Record<string, string | number | boolean> = {}, ...children: (Node | string)[]): HTMLElementTagNameMap[K] {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === false) continue;
    el.setAttribute(k, v === true ? '' : String(v));
  }
  el.append(...children);
  return el;
}

/** A labelled row: <div class="row"><label for=id>text</label>control…</div>. */
export function row(label: string, ...controls: HTMLElement[]): HTMLDivElement {
  const first = controls[0];
  if (first && !first.id) first.id = `f-${label.replace(/\W+/g, '-').toLowerCase()}`;
  return h('div', { class: 'row' }, h('label', { for: first?.id ?? '' }, label), ...controls);
}

export function fieldset(title: string, ...children: HTMLElement[]): HTMLFieldSetElement {
  return h('fieldset', {}, h('legend', {}, title), ...children);
}

/** Reads a number input, clamped to its min/max; the fallback when it is empty or not a number. */
export function numberOf(input: HTMLInputElement, fallback: number): number {
  const v = Number(input.value);
  if (input.value.trim() === '' || !Number.isFinite(v)) return fallback;
  const lo = input.min === '' ? -Infinity : Number(input.min), hi = input.max === '' ? Infinity : Number(input.max);
  return Math.min(hi, Math.max(lo, v));
}

/** Offers text as a file download. */
export function download(name: string, data: string | Uint8Array, type = 'application/json'): void {
  const blob = new Blob([data as BlobPart], { type });
  const a = h('a', { href: URL.createObjectURL(blob), download: name });
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

/** Largest file the app reads (bytes); beyond it the browser's memory, not the file, is the problem. */
export const MAX_FILE_BYTES = 256 << 20;

/**
 * The bytes of a file the user picked or dropped, or one line saying why not (too large, unreadable:
 * a file deleted since it was picked, a folder dropped). Never rejects.
 */
export async function readFileBytes(file: File): Promise<{ ok: true; value: Uint8Array } | { ok: false; error: string }> {
  if (file.size > MAX_FILE_BYTES) {
    return { ok: false, error: `${file.name}: ${(file.size / 2 ** 20).toFixed(0)} MiB is more than the ${MAX_FILE_BYTES / 2 ** 20} MiB the app reads (latticework verify and plan on the command line read any size)` };
  }
  try { return { ok: true, value: new Uint8Array(await file.arrayBuffer()) }; } catch (e) {
    return { ok: false, error: `${file.name}: cannot read the file (${(e as Error).message})` };
  }
}
