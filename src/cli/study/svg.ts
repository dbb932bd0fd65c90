import * as vega from 'vega';
import { compile, type TopLevelSpec } from 'vega-lite';

/**
 * Renders a Vega-Lite spec to SVG text headlessly (vega's 'none' renderer, no canvas or DOM needed).
 * vega + vega-lite are used because they draw log axes, facets and legends as a paper wants them.
 */
export async function renderSvg(spec: Record<string, unknown>): Promise<string> {
  const view = new vega.View(vega.parse(compile(spec as unknown as TopLevelSpec).spec), { renderer: 'none' });
  try { return await view.toSVG(); } finally { view.finalize(); }
}
