// SummaryFigures as JSON, and the factory of run contributions (see run_contribution.hpp).
#include "pipeline/run_contribution.hpp"

#include "dem/bonds.hpp"

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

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

namespace {

// Bonds: their files are written with the run's other outputs (RunOutputs::finish); here the figures.
class BondsContribution final : public RunContribution {
 public:
  explicit BondsContribution(const dem::BondEffect& bonds) : bonds_(bonds) {}
  std::string name() const override { return "bonds"; }
  void finish(const dem::Simulation&, StagedOutputs&, SummaryFigures& figures) override {
    figures.set("intact_bonds_start", static_cast<std::int64_t>(bonds_.initial_count()));
    figures.set("intact_bonds_end", static_cast<std::int64_t>(bonds_.intact_count()));
    figures.set("bond_breaks", static_cast<std::int64_t>(bonds_.breaks().size()));
    figures.set("bonds_removed_with_balls", static_cast<std::int64_t>(bonds_.removed_with_balls()));
    spdlog::info("bonds ({}): {} made at t = {:.4g} s, {} intact at the end, {} broke, {} left intact with their balls", bonds_.settings().law,
                 bonds_.initial_count(), bonds_.intact_series().empty() ? 0.0 : bonds_.intact_series().front().time, bonds_.intact_count(),
                 bonds_.breaks().size(), bonds_.removed_with_balls());
  }

 private:
  const dem::BondEffect& bonds_;
};

}  // namespace

std::vector<std::unique_ptr<RunContribution>> make_run_contributions(const SceneConfig& /*config*/, const dem::Simulation& simulation,
                                                                     std::optional<WaterCoupling> water) {
  std::vector<std::unique_ptr<RunContribution>> contributions;
  if (water) contributions.push_back(make_water_contribution(std::move(*water)));
  if (const auto* bonds = dynamic_cast<const dem::BondEffect*>(simulation.find_effect("bonds")))
    contributions.push_back(std::make_unique<BondsContribution>(*bonds));
  return contributions;
}

}  // namespace talus::pipeline
