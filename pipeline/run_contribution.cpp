// SummaryFigures as JSON, and the factory of run contributions (see run_contribution.hpp).
#include "pipeline/run_contribution.hpp"

#include <nlohmann/json.hpp>

#include <cmath>

namespace talus::pipeline {

void SummaryFigures::set(const std::string& key, Value value) {
  for (auto& [existing, old] : entries_)
    if (existing == key) {
      old = std::move(value);
      return;
    }
  entries_.emplace_back(key, std::move(value));
}

std::string SummaryFigures::json() const {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& [key, value] : entries_) {
    if (const auto* number = std::get_if<double>(&value)) {
      j[key] = std::isfinite(*number) ? nlohmann::ordered_json(*number) : nlohmann::ordered_json(nullptr);
    } else if (const auto* integer = std::get_if<std::int64_t>(&value)) {
      j[key] = *integer;
    } else if (const auto* text = std::get_if<std::string>(&value)) {
      j[key] = *text;
    } else if (const auto* list = std::get_if<std::vector<std::string>>(&value)) {
      j[key] = *list;
    } else {
      j[key] = nullptr;
    }
  }
  return j.dump(2) + "\n";
}

std::vector<std::unique_ptr<RunContribution>> make_run_contributions(const SceneConfig& /*config*/,
                                                                     const dem::Simulation& /*simulation*/) {
  std::vector<std::unique_ptr<RunContribution>> contributions;
  // Water entry (coupling) and bonds add theirs here, each only when the scene switches it on.
  return contributions;
}

}  // namespace talus::pipeline
