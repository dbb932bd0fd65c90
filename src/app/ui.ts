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
