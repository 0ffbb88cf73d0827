// Helpers shared by the command-line tests (test_cli*.cpp): the usual propagation, its state, and
// reading what `sens` wrote as JSON.
#pragma once

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine_test_support.hpp"

namespace sens::test {

// A low Earth orbit, as --state.
inline const std::string leo_state = "7000,0,0,0,7.5,1";

// `sens propagate --model two_body --backend variational` followed by `args`.
inline std::vector<std::string> propagate_two_body(std::vector<std::string> args) {
  std::vector<std::string> a = {"propagate", "--model", "two_body", "--backend", "variational"};
  for (auto& e : args) a.push_back(std::move(e));
  return a;
}

inline nlohmann::json parse_json(const std::string& text) {
  try {
    return nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not valid JSON (" << e.what() << "):\n" << text;
    return nlohmann::json();
  }
}

// Whether `text` is one complete `propagate --json` object (without reporting a failure).
inline bool is_complete_result(const std::string& text) {
  try {
    const auto j = nlohmann::json::parse(text);
    return j.is_object() && j.contains("xf") && j.contains("rhs_evaluations") && j["xf"].size() == 6;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace sens::test
