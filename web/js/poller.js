// Repeats an async task every `interval` ms while `wanted()` says so; one pass at a time, never
// overlapping, stopped by the returned function (views call it when the route changes).
export function poll(task, { interval = 1500, wanted = () => true } = {}) {
  let stopped = false;
  let timer = null;
  const tick = async () => {
    timer = null;
    if (stopped) return;
    try {
      await task();
    } finally {
      if (!stopped && wanted()) timer = setTimeout(tick, interval);
    }
  };
  const start = () => {
    if (!stopped && timer === null) timer = setTimeout(tick, interval);
  };
  return {
    start,
    stop: () => {
      stopped = true;
      if (timer !== null) clearTimeout(timer);
    },
  };
}
