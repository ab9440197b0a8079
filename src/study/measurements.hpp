#pragma once
// Measurements to hold a model against, as CSV: one row per measured value,
// with the columns
//   observable   the name of an observable of the study (e.g. angle_of_repose_deg)
//   value        the measured value, in the observable's units
//   uncertainty  its standard uncertainty (> 0), same units
//   source       where it comes from (optional)
// and any other column a condition (diameter_mm, moisture, ...). Lines starting
// with # are comments. Errors name the file and the line.
#include <map>
#include <string>
#include <vector>

namespace sinterdem {

struct Measurement {
    std::string observable;
    std::map<std::string, std::string> conditions;  // column -> value as written
    double value = 0, uncertainty = 0;
    std::string source;
    int line = 0;
};

struct MeasurementTable {
    std::string file;
    std::vector<std::string> condition_columns;  // in the file's order
    std::vector<Measurement> rows;
};

MeasurementTable read_measurements(const std::string& path);

// Writes the table back in the same format (for synthetic data).
std::string measurements_csv(const MeasurementTable& t, const std::string& comment);

}  // namespace sinterdem
