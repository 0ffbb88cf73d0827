// sens CLI: results as JSON and as text, and writing files atomically.
#pragma once

#include <nlohmann/json.hpp>
#include <sens/problem.hpp>
#include <string>
#include <vector>

namespace sens::cli {

// The `propagate --json` object (see README): doubles round-trip bit-exactly.
nlohmann::json result_json(const std::string& model, const std::string& backend, const std::vector<double>& x0,
                           const Result& r);

// Writes `text` to PATH via a temporary file renamed into place, so a failure leaves nothing
// half-written; "-" writes to standard output.
void write_output(const std::string& path, const std::string& text);

std::string summary_text(const std::string& model, const std::string& backend, const Result& r);

}  // namespace sens::cli
