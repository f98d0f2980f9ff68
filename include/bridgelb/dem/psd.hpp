#pragma once
// Particle size distributions: discrete classes, a lognormal fitted to d10/d50/d90, or a
// sieve table of cumulative passing fractions. Sieve analyses and LCM specifications give
// fractions by volume (mass); `Basis::Volume` converts them to the number distribution that
// insertion draws from (number weight ∝ volume weight / d³). Percentiles are by volume.
#include <limits>
#include <random>
#include <vector>

namespace bridgelb::dem {

class SizeDistribution {
public:
    enum class Basis { Volume, Number };
    /// Diameters d (m) with fractions that sum to 1 (InputError otherwise).
    static SizeDistribution classes(std::vector<double> d, std::vector<double> fractions, Basis b);
    /// Lognormal with median d50 and σ = ln(d90/d10)/(2·1.28155), truncated to [dmin, dmax].
    static SizeDistribution lognormal(double d10, double d50, double d90, Basis b, double dmin = 0,
                                      double dmax = std::numeric_limits<double>::infinity());
    /// Sieve sizes (m, ascending) and cumulative passing fractions rising from 0 to 1,
    /// log-uniform within each interval.
    static SizeDistribution sieve(std::vector<double> sizes, std::vector<double> passing, Basis b);

    /// One diameter drawn by number (m).
    double sample(std::mt19937_64& rng) const;
    double min_diameter() const { return dmin_; }
    double max_diameter() const { return dmax_; }

private:
    enum class Kind { Classes, Lognormal, Sieve } kind_ = Kind::Classes;
    std::vector<double> d_, w_;  // classes: diameters and cumulative number weights;
                                 // sieve: sizes and cumulative number weights per interval
    Basis basis_ = Basis::Volume;
    double mu_ = 0, sigma_ = 0;  // lognormal, number basis
    double dmin_ = 0, dmax_ = 0;
};

/// Diameter below which the fraction q (0..1) of the total volume lies (d10: q = 0.1).
double volume_percentile(std::vector<double> d, double q);

}  // namespace bridgelb::dem
