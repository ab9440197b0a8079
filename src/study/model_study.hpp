#pragma once
// The model held against measurements (README.md, "The model against measurements"): a case
// template, measurements at conditions, the observables that answer them, the parameters that may
// be calibrated and the candidate effects that may be missing.
//
// The study file (TOML), paths relative to it:
//   case = "../rolling/rolling.toml"     measurements = "measured.csv"
//   out = "study"   seeds = [1, 2]   jobs = 2   threads = 1
//   runs = "runs"                      the run cache (default <out>/runs), shareable
//   set = ["run.duration=\"2 s\""]    overrides of the template for every run
//   hold_out = [7]                     measurement lines kept out of the fit
//   against = "reference.csv"          diagnose the change from these measurements
//   slope_condition = "diameter_mm"    the condition the scaling sentence uses
//   [conditions.diameter_mm]  keys = ["insertions.0.sizes.0.diameter"], unit = "mm",
//                             range = [2, 16] (where a new measurement may be proposed)
//   [observables.runout_m]    probe = "runout", column = "x_m", scale = 1
//   [[parameters]]  name, key, unit, value, min, max, step (calibrated)
//   [[candidates]]  name, key, unit, strengths = [..] (diagnosed; off: the key
//                   as the template has it, or absent); keys = [..] in place
//                   of key sets them all alike; scale = true makes each
//                   strength a factor on the keys' values at every row
// Every run is the template with --set overrides (the conditions of a row, the
// parameters, the effects switched on, the seed), kept in out/runs/<hash>/, so
// a run is done once and every command after reuses it; a run whose resolved
// case equals a finished run's (its case.resolved.toml) is that run.
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "study/measurements.hpp"

namespace sinterdem {
struct Case;
}

namespace sinterdem {

struct ConditionSpec {
    std::string column;
    std::vector<std::string> keys;
    std::string unit;           // appended to the value ("4" -> "4 mm"); empty: as written
    std::vector<double> range;  // empty, or {min, max}: where diagnose may propose a row
};

struct ObservableSpec {
    std::string name, probe, column;
    double scale = 1;  // probe value x scale = the measurement's units
};

struct ParameterSpec {
    std::string name, key, unit;
    double value = 0, min = 0, max = 0, step = 0;
};

struct CandidateSpec {
    std::string name, key, unit;  // key: the first of keys
    std::vector<double> strengths;
    std::vector<std::string> keys;  // every key it sets (the particles' law and walls' own)
    // The strength is a factor on each key's value in the case at the row's
    // conditions (a stiffness that grows with the size scales with it); off = 1.
    bool scale = false;
};

struct ModelStudy {
    std::string file, case_file, out;
    std::string runs;  // the run cache: `runs`, or <out>/runs
    std::vector<std::uint64_t> seeds;
    int jobs = 1, threads = 1;
    std::vector<std::string> set;
    MeasurementTable measurements;
    std::vector<int> hold_out;  // measurement lines
    std::vector<ConditionSpec> conditions;
    std::vector<ObservableSpec> observables;
    std::vector<ParameterSpec> parameters;
    std::vector<CandidateSpec> candidates;
    std::string slope_condition;  // the condition column of the scaling sentence
    MeasurementTable reference;   // `against`: diagnose the change from it (empty: none)
};

// Throws InputError with the file, line and key; `measurements` replaces the
// study's file and `against` its reference when not empty.
ModelStudy read_model_study(const std::string& path, const std::string& measurements = "",
                            const std::string& against = "");

// A model: parameter values and the strengths of effects switched on, by name
// (a parameter's or a candidate's); what is not named is as the template has it.
using Model = std::map<std::string, double>;
Model working_model(const ModelStudy& s);  // the parameters at their values

// The file a study writes in a run's folder once the run has ended well.
inline constexpr const char* finished_marker = "finished";

struct RunRequest {
    std::string dir;
    std::vector<std::string> overrides;  // --set values
};
// Runs what is not done yet (`sinterdem run` for each; see app/run_pool).
using Executor = std::function<void(const std::vector<RunRequest>&)>;

struct RowResult {
    double mean = 0, sd = 0;  // over the seeds that gave a number
    int runs = 0, failed = 0;
};
// The model's answer to every measurement row, running what is missing.
std::vector<RowResult> evaluate(const ModelStudy& s, const Model& m, const Executor& run);
std::string model_text(const ModelStudy& s, const Model& m);  // "adhesion = 0.7 mN, ..."
// A row's conditions in the measurements' column order: "diameter_mm = 4, drop_mm = 60",
// or with other separators ("diameter_mm=4 drop_mm=60" for a table).
std::string conditions_text(const ModelStudy& s, const std::map<std::string, std::string>& c,
                            const std::string& equals = " = ", const std::string& between = ", ");

struct Comparison {
    std::vector<RowResult> model;
    std::vector<double> residual, z;  // measured - model; z with both uncertainties
    std::vector<bool> fitted;         // false for held-out and failed rows
    double chi2 = 0;
    int rows = 0;          // rows in chi2
    double p_value = NAN;  // P(chi2 this large from the noise alone), `rows` dof
    // The model's replicate scatter is estimated (two seeds or more at every
    // fitted row); with one seed it is unknown and counted as zero.
    bool scatter_known = false;
};
Comparison compare(const ModelStudy& s, const std::vector<RowResult>& model);
// "consistent with the noise (chi2 = 3.1 over 4 rows, p = 0.54)" or "not
// consistent ...", with a word when the model's scatter is unknown.
std::string compare_verdict(const Comparison& c);

// Runs one evaluation of a model costs: the rows' distinct conditions times
// the seeds (rows that share their conditions share their runs).
int runs_per_model(const ModelStudy& s);

struct Diagnosis {
    enum class Verdict { nothing_missing, missing, look_alike, outside_candidates };
    struct Candidate {
        std::string name;
        double strength = 0;  // that explains most, along its fingerprint, within the key's range
        double chi2_drop = 0, fraction = 0;
        // The drop's significance for the one parameter it adds: the
        // likelihood-ratio statistic against chi-squared with 1 dof, times the
        // number of candidates (Bonferroni: the best of several is taken).
        double p_value = NAN;
        bool significant = false;
        double angle_to_first_deg = NAN;  // between its fingerprint and the first's (sigma units)
        double slope = NAN;  // log-log slope of its fingerprint over the first condition
        bool zero = false;   // its fingerprint is below the noise everywhere
        // Why the case refuses the strength the secant asks for (a force below
        // zero, say); `strength` is then the edge of the key's range, and the
        // drop and fraction are those at that edge. Empty when accepted.
        std::string outside;
        double secant_strength = NAN;                  // what the secant asked for
        std::vector<std::vector<double>> fingerprint;  // per strength, per row
        int runs = 0;
    };
    std::vector<Candidate> ranked;  // most explaining first
    double chi2 = 0, residual_slope = NAN;
    int rows = 0;
    double p_value = NAN;         // of chi2 over `rows`, from the noise alone
    bool against = false;         // the residual is the change from the reference
    double along_parameters = 0;  // share of chi2 along the calibrated parameters' directions
    Verdict verdict = Verdict::outside_candidates;
    std::string proposal;  // for look-alikes: the measurement that tells them apart
    std::string sentence;
};
Diagnosis diagnose(const ModelStudy& s, const Model& base, const Executor& run);

struct Calibration {
    std::vector<std::string> names;
    std::vector<std::vector<double>> path;  // values at each accepted iteration
    std::vector<double> chi2_path;
    std::vector<double> value, sigma;
    std::vector<double> min, max;  // each parameter's bounds, as fitted within
    double chi2_dof_before = 0, chi2_dof_after = 0, held_out_chi2_per_row = NAN;
    int dof = 0, held_out_rows = 0, runs = 0;
    std::vector<std::string> log;  // one line per iteration
};
// Levenberg-Marquardt on forward differences with common random numbers (the
// same seeds at every point), within the parameters' bounds. `with` names
// candidates to add as parameters (start: half their largest strength, or
// name=start; bounds 0 to twice that; finite-difference step a quarter of it).
Calibration calibrate(const ModelStudy& s, const std::vector<std::string>& with, int iterations,
                      const Executor& run, const std::function<void(const std::string&)>& print);

// For runs too noisy for finite differences (one seed of an angle of repose):
// a quadratic surrogate of every row's model value, fitted by least squares to
// runs on a design over the bounds (5 points for one parameter, a 3 x 3 grid
// for two), minimised over the bounds; a run at the minimum is added to the
// design and the fit repeated, up to `iterations` times or until the minimum
// moves by less than 1% of the range. The scatter of the runs about the
// surrogate is taken as the simulation's noise and enters the uncertainties;
// the fitted values' standard errors are from the curvature of the surrogate's
// chi2 (chi2 rising by 1). At most two parameters.
Calibration calibrate_surrogate(const ModelStudy& s, const std::vector<std::string>& with,
                                int iterations, const Executor& run,
                                const std::function<void(const std::string&)>& print);

// What both calibrations share: the parameters they fit (the study's, and the
// candidates named in `with`), and the error on the rows held out of the fit.
std::vector<ParameterSpec> calibration_parameters(const ModelStudy& s,
                                                  const std::vector<std::string>& with);
void add_held_out_error(const ModelStudy& s, const Comparison& final, Calibration& out);

// What the study's commands share.
// Key and unit of a model entry (a parameter's or a candidate's); throws for an unknown name.
std::pair<std::string, std::string> key_of(const ModelStudy& s, const std::string& name);
// The --set values of one run: the study's set, the row's conditions, the model, the seed.
std::vector<std::string> run_overrides(const ModelStudy& s, const Measurement& row, const Model& m,
                                       std::uint64_t seed);
const ObservableSpec& observable(const ModelStudy& s, const Measurement& row);
// A row's standard uncertainty: the measurement's and the model mean's (sd / sqrt(runs)).
double sigma_of(const Measurement& m, const RowResult& r);
// Log-log slope of |y| over `rows` against the slope condition, when all y share a sign.
double loglog_slope(const ModelStudy& s, const std::vector<int>& rows,
                    const std::vector<double>& y);
// The value a key has in the template (with the study's set), in `unit`; 0
// when the template does not have it (an effect that is off).
double template_value(const Case& c, const std::string& key, const std::string& unit);

// Appends a row to out/ledger.csv: time, command, model, chi2/dof, rows, commit.
void append_ledger(const ModelStudy& s, const std::string& command, const Model& m, double chi2,
                   int dof);

}  // namespace sinterdem
