// The figures' colours, one per meaning; the browser test looks for them on the canvases.
export const COLORS = {
  stress: '#1b1b1b',
  burst: '#c62828',
  average: '#1565c0',
  broken: '#7b7b7b',
  pre: '#1f5fa8',
  post: '#d9822b',
  peak: '#6a1b9a',
};
