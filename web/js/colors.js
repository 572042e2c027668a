// The figures' colours, one per meaning; the browser test looks for them on the canvases.
export const COLORS = {
  stress: '#1b1b1b',
  burst: '#c62828',
  average: '#1565c0',
  broken: '#7b7b7b',
  pre: '#1f5fa8',
  post: '#d9822b',
  peak: '#6a1b9a',
  cursor: '#00a884',
};

// One colour per run where runs are drawn together (the compare view), in selection order.
export const RUN_COLORS = ['#1f5fa8', '#d9822b', '#2e7d32', '#c2185b', '#6d4c41', '#00838f', '#7b1fa2', '#9e9d24'];

// An ensemble's pooled densities and their fit, drawn over the members' own densities (in the
// members' RUN_COLORS, tinted): colours no member uses.
export const POOLED = { points: '#1b1b1b', fit: '#e41a1c' };

// The colour mixed with white, `share` of it kept: faint but opaque, so the test finds it exactly.
export function tint(hex, share = 0.45) {
  const c = [1, 3, 5].map((k) => parseInt(hex.slice(k, k + 2), 16));
  return `#${c.map((v) => Math.round(255 - share * (255 - v)).toString(16).padStart(2, '0')).join('')}`;
}
