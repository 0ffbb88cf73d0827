// sens CLI: a propagation result as JSON and as text.
#pragma once

#include <nlohmann/json.hpp>
#include <sens/problem.hpp>
#include <string>
#include <vector>

namespace sens::cli {

// The `propagate --json` object (docs/reference/cli.md): doubles round-trip bit-exactly.
nlohmann::json result_json(const std::string& model, const std::string& backend, const std::vector<double>& x0,
                           const Result& r, const std::vector<std::string>& wrt = {});

// `j` as the CLI writes JSON: indented by 2, one trailing newline; text that is not valid UTF-8
// (from a plugin) replaced rather than thrown on.
std::string json_text(const nlohmann::json& j, int indent = 2);

// The text summary of `propagate` (doubles to 17 digits; backend diagnostics escaped).
std::string summary_text(const std::string& model, const std::string& backend, const Result& r);

}  // namespace sens::cli
