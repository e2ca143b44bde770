#include "gather/filters.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "runtime/kernels.hpp"

namespace ewa {
namespace detail {

namespace {

// Keys cubic family (Mitchell & Netravali's B, C), ImageMagick's Robidoux parameters.
constexpr double kRobidouxB = 0.37821575509399867;
constexpr double kRobidouxC = 0.31089212245300067;
// Zeros of jinc(x) = 2 J1(pi x) / (pi x): the first, and the third (3 lobes: the support).
constexpr double kJincZero1 = 1.2196698912665045;
constexpr double kJincZero3 = 3.2383154841662362;
// Level targets of the table filters (minor-axis variance in level texels^2), chosen on the
// quality benchmark (docs/design.md, "Robidoux and Lanczos"): at 4 and 9 Robidoux scores up
// to 4.8 and 0.8 dB below its exact filter (the binomial levels alias a little near their
// Nyquist, which the Gaussian filters away and the sharp filters pass); at 16 Lanczos stays
// within 0.3 dB on every scene but Robidoux is 1.0 dB below on checker_shrink0.1 (25: 0.5,
// 36: 0.33, 64: 0.15).
constexpr double kRobidouxLevelTarget = 36.0;
constexpr double kLanczosLevelTarget = 16.0;

double keysCubic(double x, double B, double C) {
    x = std::abs(x);
    if (x < 1) {
        return ((12 - 9 * B - 6 * C) * x * x * x + (-18 + 12 * B + 6 * C) * x * x + (6 - 2 * B)) /
               6;
    }
    if (x < 2) {
        return ((-B - 6 * C) * x * x * x + (6 * B + 30 * C) * x * x + (-12 * B - 48 * C) * x +
                (8 * B + 24 * C)) /
               6;
    }
    return 0;
}

double jinc(double x) {
    if (std::abs(x) < 1e-8) return 1;
    double px = CV_PI * x;
    return 2 * std::cyl_bessel_j(1.0, px) / px;
}

double lanczosExact(double r) {
    return r >= kJincZero3 ? 0.0 : jinc(r) * jinc(r * kJincZero1 / kJincZero3);
}

}  // namespace

double filterSupport(Filter f, const Params& p) {
    switch (f) {
        case Filter::Robidoux:
            return 2.0;
        case Filter::Lanczos:
            return kJincZero3;
        default:
            return p.cutoff;
    }
}

double filterWeight(Filter f, double r) {
    switch (f) {
        case Filter::Robidoux:
            return keysCubic(r, kRobidouxB, kRobidouxC);
        case Filter::Lanczos: {
            // Bessel functions cost ~1 us each: the reference reads them from a 2^16-entry
            // double table over r (linear interpolation, error below 1e-9).
            constexpr int n = 1 << 16;
            static const std::vector<double> table = [] {
                std::vector<double> t(n + 2, 0.0);
                for (int k = 0; k <= n; ++k) t[k] = lanczosExact(k * kJincZero3 / n);
                return t;
            }();
            if (r >= kJincZero3) return 0.0;
            double x = r * n / kJincZero3;
            int k = static_cast<int>(x);
            return table[k] + (x - k) * (table[k + 1] - table[k]);
        }
        default:
            return std::exp(-0.5 * r * r);
    }
}

std::vector<double> lanczosPolynomial() {
    // Chebyshev interpolation at the degree + 1 Chebyshev nodes of [-1, 1], x = 2 q / S^2 - 1,
    // then the series in the monomials of x (T0 = 1, T1 = x, T(k+1) = 2 x T(k) - T(k-1)).
    constexpr int n = EWA_WEIGHT_POLY_DEGREE;
    const double s2 = kJincZero3 * kJincZero3;
    std::vector<double> fx(n + 1), cheb(n + 1, 0.0), mono(n + 1, 0.0);
    for (int k = 0; k <= n; ++k) {
        double x = std::cos(CV_PI * (k + 0.5) / (n + 1));
        fx[k] = lanczosExact(std::sqrt((x + 1) * s2 / 2));
    }
    for (int j = 0; j <= n; ++j) {
        for (int k = 0; k <= n; ++k) cheb[j] += fx[k] * std::cos(CV_PI * j * (k + 0.5) / (n + 1));
        cheb[j] *= (j == 0 ? 1.0 : 2.0) / (n + 1);
    }
    std::vector<double> prev(n + 1, 0.0), cur(n + 1, 0.0), next(n + 1);
    prev[0] = 1;  // T0
    cur[1] = 1;   // T1
    for (int i = 0; i <= n; ++i) mono[i] += cheb[0] * prev[i] + cheb[1] * cur[i];
    for (int j = 2; j <= n; ++j) {
        for (int i = 0; i <= n; ++i) next[i] = (i > 0 ? 2 * cur[i - 1] : 0.0) - prev[i];
        for (int i = 0; i <= n; ++i) mono[i] += cheb[j] * next[i];
        prev.swap(cur);
        cur.swap(next);
    }
    return mono;
}

std::string filterWeightOptions(Filter f) {
    if (f == Filter::Robidoux) {
        return cv::format(" -DTABLE_CUBIC=1 -DTABLE_POLY=0 -DCUBIC_B=%.9gf -DCUBIC_C=%.9gf",
                          kRobidouxB, kRobidouxC);
    }
    if (f != Filter::Lanczos) return " -DTABLE_CUBIC=0 -DTABLE_POLY=0";
    static const std::string options = [] {
        std::string o = cv::format(" -DTABLE_CUBIC=0 -DTABLE_POLY=1 -DPOLY_SCALE=%.9gf",
                                   2 / (kJincZero3 * kJincZero3));
        std::vector<double> c = lanczosPolynomial();
        for (size_t i = 0; i < c.size(); ++i) o += cv::format(" -DPOLY_%zu=%.9gf", i, c[i]);
        return o;
    }();
    return options;
}

double filterPrefilterScale(Filter f) { return f == Filter::Gaussian ? 1.0 : 0.0; }

double filterLevelTarget(Filter f) {
    switch (f) {
        case Filter::Robidoux:
            return kRobidouxLevelTarget;
        case Filter::Lanczos:
            return kLanczosLevelTarget;
        default:
            return EWA_LEVEL_TARGET_VAR;
    }
}

double filterLevelFloor(Filter f, const Params& p) {
    return f == Filter::Gaussian ? p.sigma_r * p.sigma_r : 1.0;
}

}  // namespace detail
}  // namespace ewa
