// The compare view's address, apart from the view itself so the runs list can link to it
// without loading the plot library (a list must render even when that library fails).
export function compareHash(ids, phase) {
  return `#/compare?runs=${ids.map(encodeURIComponent).join(',')}${phase && phase !== 'pre' ? `&phase=${phase}` : ''}`;
}

export function parseRunIds(text) {
  return [...new Set(String(text ?? '').split(',').map((s) => s.trim()).filter((s) => /^\d+$/.test(s)))];
}
