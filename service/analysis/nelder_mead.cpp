#include "analysis/nelder_mead.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace rockdem::analysis {

NelderMeadResult nelder_mead(const std::function<double(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x0,
                             const NelderMeadOptions& opt) {
    const int n = static_cast<int>(x0.size());
    if (n < 1) throw std::invalid_argument("nelder_mead: needs at least one parameter");
    int evals = 0;
    auto eval = [&](const Eigen::VectorXd& x) {
        ++evals;
        double v = f(x);
        return std::isfinite(v) ? v : std::numeric_limits<double>::infinity();
    };

    std::vector<Eigen::VectorXd> xs(n + 1, x0);
    std::vector<double> fs(n + 1);
    for (int k = 0; k < n; ++k) xs[k + 1][k] += opt.initial_step;
    for (int k = 0; k <= n; ++k) fs[k] = eval(xs[k]);

    std::vector<int> idx(n + 1);
    bool converged = false;
    while (evals < opt.max_evaluations) {
        std::iota(idx.begin(), idx.end(), 0);
        std::sort(idx.begin(), idx.end(), [&](int a, int b) { return fs[a] < fs[b]; });
        const int best = idx[0], worst = idx[n], second = idx[n - 1];

        double fspread = 0, xspread = 0;
        for (int k = 1; k <= n; ++k) {
            fspread = std::max(fspread, std::abs(fs[idx[k]] - fs[best]));
            xspread = std::max(xspread, (xs[idx[k]] - xs[best]).lpNorm<Eigen::Infinity>());
        }
        if (std::isfinite(fs[best]) && fspread <= opt.f_tolerance * (1 + std::abs(fs[best])) &&
            xspread <= opt.x_tolerance) {
            converged = true;
            break;
        }

        Eigen::VectorXd centroid = Eigen::VectorXd::Zero(n);
        for (int k = 0; k < n; ++k) centroid += xs[idx[k]];
        centroid /= n;

        Eigen::VectorXd xr = centroid + (centroid - xs[worst]);
        double fr = eval(xr);
        if (fr < fs[best]) {
            Eigen::VectorXd xe = centroid + 2.0 * (centroid - xs[worst]);
            double fe = eval(xe);
            if (fe < fr) xs[worst] = xe, fs[worst] = fe;
            else xs[worst] = xr, fs[worst] = fr;
            continue;
        }
        if (fr < fs[second]) {
            xs[worst] = xr, fs[worst] = fr;
            continue;
        }
        // Contraction: outside when the reflection improved on the worst, inside otherwise.
        bool outside = fr < fs[worst];
        Eigen::VectorXd xc = outside ? Eigen::VectorXd(centroid + 0.5 * (xr - centroid))
                                     : Eigen::VectorXd(centroid + 0.5 * (xs[worst] - centroid));
        double fc = eval(xc);
        if (fc < (outside ? fr : fs[worst])) {
            xs[worst] = xc, fs[worst] = fc;
            continue;
        }
        for (int k = 1; k <= n; ++k) {
            xs[idx[k]] = xs[best] + 0.5 * (xs[idx[k]] - xs[best]);
            fs[idx[k]] = eval(xs[idx[k]]);
        }
    }
    int best = static_cast<int>(std::min_element(fs.begin(), fs.end()) - fs.begin());
    return {xs[best], fs[best], evals, converged};
}

}  // namespace rockdem::analysis
