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
