#include "bridgelb/dem/psd.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "bridgelb/core/error.hpp"

namespace bridgelb::dem {
namespace {
constexpr double kZ90 = 1.2815515655446004;  // standard normal quantile of 0.9
double uniform(std::mt19937_64& rng) { return std::uniform_real_distribution<double>(0.0, 1.0)(rng); }
int pick(const std::vector<double>& cum, double u) {
    return int(std::upper_bound(cum.begin(), cum.end(), u * cum.back()) - cum.begin());
}
}  // namespace

SizeDistribution SizeDistribution::classes(std::vector<double> d, std::vector<double> f, Basis b) {
    if (d.empty() || d.size() != f.size())
        throw InputError(fmt::format("PSD classes: {} diameters but {} fractions", d.size(), f.size()));
    double sum = 0;
    for (std::size_t k = 0; k < d.size(); ++k) {
        if (!(d[k] > 0)) throw InputError(fmt::format("PSD classes: diameter {} m must be > 0", d[k]));
        if (f[k] < 0) throw InputError(fmt::format("PSD classes: fraction {} must be >= 0", f[k]));
        sum += f[k];
    }
    if (std::abs(sum - 1) > 1e-6)
        throw InputError(fmt::format("PSD fractions sum to {:.6g}, not 1", sum));
    SizeDistribution s;
    s.kind_ = Kind::Classes, s.basis_ = b, s.d_ = d;
    s.w_.resize(d.size());
    double c = 0;
    for (std::size_t k = 0; k < d.size(); ++k)
        s.w_[k] = c += b == Basis::Volume ? f[k] / (d[k] * d[k] * d[k]) : f[k];
    s.dmin_ = *std::min_element(d.begin(), d.end()), s.dmax_ = *std::max_element(d.begin(), d.end());
    return s;
}

SizeDistribution SizeDistribution::lognormal(double d10, double d50, double d90, Basis b, double dmin,
                                             double dmax) {
    if (!(d10 > 0 && d10 < d50 && d50 < d90))
        throw InputError(fmt::format("lognormal PSD needs 0 < d10 < d50 < d90 (got {}, {}, {})", d10, d50, d90));
    SizeDistribution s;
    s.kind_ = Kind::Lognormal, s.basis_ = b;
    s.sigma_ = std::log(d90 / d10) / (2 * kZ90);
    // A lognormal by volume with median d50 is a lognormal by number with median
    // d50 exp(−3σ²) (Hatch–Choate).
    s.mu_ = std::log(d50) - (b == Basis::Volume ? 3 * s.sigma_ * s.sigma_ : 0.0);
    s.dmin_ = std::max(dmin, 0.0), s.dmax_ = dmax;
    if (!std::isfinite(s.dmax_)) s.dmax_ = std::exp(std::log(d50) + 6 * s.sigma_);
    if (s.dmin_ <= 0) s.dmin_ = std::exp(s.mu_ - 6 * s.sigma_);
    if (s.dmin_ >= s.dmax_) throw InputError("lognormal PSD: truncation dmin must be < dmax");
    return s;
}

SizeDistribution SizeDistribution::sieve(std::vector<double> sizes, std::vector<double> passing, Basis b) {
    if (sizes.size() < 2 || sizes.size() != passing.size())
        throw InputError(fmt::format("sieve PSD: need >= 2 sizes with as many passing fractions (got {} and {})",
                                     sizes.size(), passing.size()));
    for (std::size_t k = 0; k < sizes.size(); ++k) {
        if (!(sizes[k] > 0) || (k > 0 && sizes[k] <= sizes[k - 1]))
            throw InputError("sieve PSD: sizes must be positive and strictly increasing");
        if (k > 0 && passing[k] < passing[k - 1])
            throw InputError("sieve PSD: cumulative passing fractions must not decrease");
    }
    if (std::abs(passing.front()) > 1e-6 || std::abs(passing.back() - 1) > 1e-6)
        throw InputError(fmt::format("sieve PSD: cumulative passing fractions must rise from 0 to 1 (got {} to {}); "
                                     "PSD fractions must sum to 1",
                                     passing.front(), passing.back()));
    SizeDistribution s;
    s.kind_ = Kind::Sieve, s.basis_ = b, s.d_ = sizes;
    s.w_.resize(sizes.size() - 1);
    double c = 0;
    for (std::size_t k = 0; k + 1 < sizes.size(); ++k) {
        const double dp = passing[k + 1] - passing[k];
        const double a = sizes[k], z = sizes[k + 1];
        // Volume spread log-uniformly over [a, z] has number weight ∝ ∫ d⁻³ dln d.
        s.w_[k] = c += b == Basis::Volume ? dp * (std::pow(a, -3) - std::pow(z, -3)) / (3 * std::log(z / a)) : dp;
    }
    s.dmin_ = sizes.front(), s.dmax_ = sizes.back();
    return s;
}

double SizeDistribution::sample(std::mt19937_64& rng) const {
    switch (kind_) {
        case Kind::Classes:
            return d_[std::min<std::size_t>(pick(w_, uniform(rng)), d_.size() - 1)];
        case Kind::Lognormal: {
            std::normal_distribution<double> n(mu_, sigma_);
            for (;;) {
                const double d = std::exp(n(rng));
                if (d >= dmin_ && d <= dmax_) return d;
            }
        }
        case Kind::Sieve: {
            const std::size_t k = std::min<std::size_t>(pick(w_, uniform(rng)), w_.size() - 1);
            const double a = d_[k], z = d_[k + 1], u = uniform(rng);
            if (basis_ == Basis::Number) return a * std::pow(z / a, u);
            // Inverse CDF of the number density ∝ d⁻⁴ on [a, z].
            const double ia = std::pow(a, -3), iz = std::pow(z, -3);
            return std::pow(ia - u * (ia - iz), -1.0 / 3.0);
        }
    }
    return dmin_;
}

double volume_percentile(std::vector<double> d, double q) {
    std::sort(d.begin(), d.end());
    double tot = 0;
    for (double x : d) tot += x * x * x;
    double c = 0;
    for (std::size_t k = 0; k < d.size(); ++k) {
        const double v = d[k] * d[k] * d[k];
        if (c + v >= q * tot) {
            if (k == 0) return d[0];
            // Interpolate between the two diameters around the percentile.
            const double f = (q * tot - c) / v;
            return d[k - 1] + f * (d[k] - d[k - 1]);
        }
        c += v;
    }
    return d.empty() ? 0 : d.back();
}

}  // namespace bridgelb::dem
