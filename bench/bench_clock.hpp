#pragma once
// What every benchmark prints beside its wall times: the process's CPU seconds (all threads;
// robust to other jobs sharing the cores) and the load average the figures were taken at.
#include <cstdlib>

#include <sys/resource.h>

namespace rockdem::bench {

inline double process_cpu_seconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
           1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

/// The 1-minute load average, −1 when the system does not tell.
inline double load_average() {
    double l[1] = {0};
    return getloadavg(l, 1) == 1 ? l[0] : -1;
}

}  // namespace rockdem::bench
