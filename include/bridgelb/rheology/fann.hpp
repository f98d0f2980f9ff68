#pragma once
// Mud from Fann (direct-indicating, six-speed, R1-B1-F1) viscometer dial readings.
//
// Conversions (R1 rotor, B1 bob, F1 spring, the API configuration):
//  * shear rate at the bob: gamma_dot = 1.703 s⁻¹ per rpm (API RP 13D, "Rheology and
//    Hydraulics of Oil-well Drilling Fluids"; 300 rpm = 511 s⁻¹, 600 rpm = 1022 s⁻¹).
//  * stress: the instrument reads the Newtonian viscosity in cP directly at 300 rpm (Fann
//    Model 35 Instruction Manual, No. 208878 Rev. N (2013), §7.1), so
//    tau = 1 cP · 511 s⁻¹ per degree = 0.511 Pa per dial degree (= 1.067 lb/100ft²; API RP 13D
//    gives 5.11 dyn/cm² per degree).
// Fits (API RP 13D relations where the law and the readings allow them):
//  * power-law with θ600 and θ300: n = log10(θ600/θ300)/log10(2) (the API "3.32 log10"; 3.32
//    is 1/log10 2 rounded, here unrounded so a power law is recovered exactly),
//    K = 0.511 θ300 / 511^n  [Pa·s^n]. Otherwise least squares of log tau on log gamma_dot.
//  * bingham with θ600 and θ300: PV = θ600 − θ300 [cP], YP = θ300 − PV [API "lb/100ft²",
//    dial units]; in SI PV = (θ600 − θ300)·1e-3 Pa·s and YP = 0.511 (θ300 − PV_cP) Pa.
//    Otherwise a linear least-squares fit tau = YP + PV gamma_dot.
//  * newtonian: least squares through the origin, tau = mu gamma_dot.
//  * herschel-bulkley: least squares of tau = tau0 + K gamma_dot^n over all readings
//    (needs ≥ 3): for fixed n the problem is linear in (tau0, K); n is found by a golden
//    section search; tau0 is held ≥ 0.
//  * carreau: not fitted (four parameters, and a Fann viscometer does not see the plateaus).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bridgelb/rheology/law.hpp"

namespace bridgelb::rheology {

inline constexpr double kFannShearRatePerRpm = 1.703;  ///< [1/s per rpm], API RP 13D
inline constexpr double kFannPaPerDegree = 0.511;      ///< [Pa per dial degree], see above
/// The six speeds of a six-speed viscometer, as case-file keys rheology.fann.rpm<N>.
inline constexpr std::array<int, 6> kFannSpeeds = {600, 300, 200, 100, 6, 3};

struct FannReading {
    double rpm = 0;
    double dial = 0;  ///< degrees
};

struct FitParameter {
    std::string name, unit;
    double value = 0;
};

struct FannFit {
    std::string law;     ///< law fitted
    std::string method;  ///< "API RP 13D (θ600, θ300)" or "least squares (N readings)"
    Law fitted;          ///< SI, with the case's regularisation parameter
    std::vector<FitParameter> parameters;   ///< SI values
    std::vector<FitParameter> field_units;  ///< the same in oil-field units (cP, lb/100ft²)
    std::vector<FannReading> readings;      ///< sorted by rpm, ascending
    std::vector<double> gamma_dot;          ///< [1/s] per reading
    std::vector<double> stress_measured;    ///< [Pa]
    std::vector<double> stress_fitted;      ///< [Pa]
    double rms_error_pa = 0;                ///< sqrt(mean (fit − measured)²)
    double max_rel_error = 0;               ///< max |fit − measured| / measured (readings > 0)
};

/// Throws InputError unless there are ≥ 2 readings at distinct positive speeds, every dial
/// reading is finite and ≥ 0, the readings do not decrease with rpm, and they are not all
/// equal. `where` prefixes messages.
void check_readings(const std::vector<FannReading>& readings, const std::string& where = "rheology.fann");

/// Fits `law` ("newtonian", "power-law", "bingham", "herschel-bulkley") to the readings.
/// papanastasiou_m [s] goes into the fitted Bingham / Herschel–Bulkley law.
FannFit fit_fann(const std::vector<FannReading>& readings, const std::string& law,
                 double papanastasiou_m = 100.0, const std::string& where = "rheology.fann");

/// Dial readings a law would give at the given speeds (for tests and the user guide).
std::vector<FannReading> fann_readings(const Law& law, const std::vector<double>& rpms);

/// Multi-line table for `bridgelb check`: parameters (SI and field units), each reading
/// with its fitted value, rms and max relative error.
std::string format(const FannFit& fit);
nlohmann::json to_json(const FannFit& fit);

}  // namespace bridgelb::rheology
