#pragma once
// The pressure drop of air through a packed bed, by Ergun's equation:
//
//   dP/L = 150 mu U (1 - e)^2 / (e^3 d^2) + 1.75 rho U^2 (1 - e) / (e^3 d)
//
// U is the superficial velocity, e the porosity, d the particle diameter
// (Ergun 1952, Chem. Eng. Prog. 48, 89). A column of cells is a series of beds:
// their pressure drops add; columns side by side share one pressure drop, so a
// column of looser bed carries more air.
#include <vector>

namespace sinterdem {

struct Air {
    double viscosity = 1.8e-5;  // Pa s (air near 20 C)
    double density = 1.2;       // kg/m^3
};

// dP/L in Pa/m for porosity e in (0, 1]; 0 for an empty cell (e = 1).
double ergun_gradient(double porosity, double velocity, double diameter, const Air& air);

// The pressure drop of a column of cells of height `cell` each, Pa.
double column_pressure_drop(const std::vector<double>& porosities, double cell, double velocity,
                            double diameter, const Air& air);

// The superficial velocity that gives the column the pressure drop dp (the
// positive root of the quadratic), m/s.
double column_velocity(const std::vector<double>& porosities, double cell, double dp,
                       double diameter, const Air& air);

}  // namespace sinterdem
