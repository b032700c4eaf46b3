// CSV writers of a run (see run_outputs.hpp). Numbers are written with 17
// significant digits so a file read back gives the same doubles.
#include "pipeline/run_outputs.hpp"

#include "dem/bonds.hpp"

#include "pipeline/errors.hpp"

#include <fmt/format.h>

namespace talus::pipeline {

RunOutputs::RunOutputs(const std::filesystem::path& run_directory, bool trajectories)
    : directory_(run_directory), energy_(run_directory / "energy.csv") {
  if (trajectories) {
    trajectories_ = std::make_unique<AtomicFile>(run_directory / "trajectories.csv");
    trajectories_->stream() << "time_s,id,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,spin_x_rad_s,spin_y_rad_s,spin_z_rad_s,radius_m,contacts\n";
  }
}

namespace {
std::uint64_t length_of(const std::map<std::string, std::uint64_t>& lengths, const std::string& file) {
  const auto it = lengths.find(file);
  if (it == lengths.end()) throw InputError("the checkpoint does not record the length of " + file);
  return it->second;
}
}  // namespace

RunOutputs::RunOutputs(const std::filesystem::path& run_directory, bool trajectories,
                       const std::map<std::string, std::uint64_t>& lengths)
    : directory_(run_directory),
      energy_(run_directory / "energy.csv", AtomicFile::ResumeAt{length_of(lengths, "energy.csv")}),
      energy_header_written_(length_of(lengths, "energy.csv") > 0) {
  if (trajectories)
    trajectories_ = std::make_unique<AtomicFile>(run_directory / "trajectories.csv",
                                                 AtomicFile::ResumeAt{length_of(lengths, "trajectories.csv")});
}

void RunOutputs::record_lengths(std::map<std::string, std::uint64_t>& lengths) {
  lengths["energy.csv"] = energy_.flushed_length();
  if (trajectories_) lengths["trajectories.csv"] = trajectories_->flushed_length();
}

void RunOutputs::write_energy(const dem::Simulation& simulation) {
  const dem::EnergyReport e = simulation.energy();
  auto& out = energy_.stream();
  if (!energy_header_written_) {
    out << "time_s,kinetic_translation_J,kinetic_rotation_J,potential_J,elastic_J";
    for (const auto& [name, joules] : e.dissipated) out << ",dissipated_" << name << "_J";
    out << ",removed_J,total_J\n";
    energy_header_written_ = true;
  }
  out << fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}", e.time, e.kinetic_translation, e.kinetic_rotation, e.potential, e.elastic);
  for (const auto& [name, joules] : e.dissipated) out << fmt::format(",{:.17g}", joules);
  out << fmt::format(",{:.17g},{:.17g}\n", e.removed, e.total());
}

void RunOutputs::write_trajectories(const dem::Simulation& simulation) {
  if (!trajectories_) return;
  const dem::Particles& p = simulation.particles();
  const std::vector<int> contacts = simulation.contact_counts();
  auto& out = trajectories_->stream();
  for (const std::size_t i : p.indices_by_id()) {  // in id order, whatever the order in memory
    const auto &x = p.position[i], &v = p.velocity[i], &w = p.spin[i];
    out << fmt::format("{:.17g},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{}\n",
                       simulation.time(), p.id[i], x.x(), x.y(), x.z(), v.x(), v.y(), v.z(), w.x(), w.y(), w.z(), p.radius[i],
                       contacts[i]);
  }
}

// bond_breaks.csv (one line per break) and bonds_intact.csv (the count when the bonds were made, after
// each step that broke some, and at the end).
void RunOutputs::write_bonds(const dem::BondEffect& bonds, double end_time, StagedOutputs& staged) {
  AtomicFile breaks(directory_ / "bond_breaks.csv");
  breaks.stream() << "time_s,ball_a,ball_b,x_m,y_m,z_m,mode\n";
  for (const dem::BondBreak& b : bonds.breaks())
    breaks.stream() << fmt::format("{:.17g},{},{},{:.17g},{:.17g},{:.17g},{}\n", b.time, b.ball_a, b.ball_b, b.position.x(), b.position.y(),
                                   b.position.z(), dem::break_mode_name(b.mode));
  staged.add(breaks);
  AtomicFile intact(directory_ / "bonds_intact.csv");
  intact.stream() << "time_s,intact_bonds\n";
  for (const dem::IntactCount& point : bonds.intact_series()) intact.stream() << fmt::format("{:.17g},{}\n", point.time, point.intact);
  if (bonds.intact_series().empty() || bonds.intact_series().back().time < end_time)
    intact.stream() << fmt::format("{:.17g},{}\n", end_time, bonds.intact_count());
  staged.add(intact);
}

void RunOutputs::finish(const dem::Simulation& simulation, const std::string& summary_json, StagedOutputs& staged) {
  AtomicFile removed(directory_ / "removed_balls.csv");
  removed.stream() << "time_s,id,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,radius_m,mass_kg,reason\n";
  for (const auto& r : simulation.removed_balls())
    removed.stream() << fmt::format("{:.17g},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{}\n", r.time, r.id,
                                    r.position.x(), r.position.y(), r.position.z(), r.velocity.x(), r.velocity.y(), r.velocity.z(),
                                    r.radius, r.mass, r.reason);
  staged.add(removed);
  if (const auto* bonds = dynamic_cast<const dem::BondEffect*>(simulation.find_effect("bonds")))
    write_bonds(*bonds, simulation.time(), staged);
  staged.add(energy_);
  if (trajectories_) staged.add(*trajectories_);
  staged.write("summary.json", summary_json);
}

void write_final_balls(const std::vector<BallOutcome>& balls, StagedOutputs& staged) {
  AtomicFile out(staged.directory() / "final_balls.csv");
  out.stream() << "id,x_m,y_m,z_m,radius_m,mass_kg,state\n";
  for (const auto& b : balls)
    out.stream() << fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{}\n", b.id, b.end.x(), b.end.y(), b.end.z(), b.radius, b.mass,
                                state_name(b.state));
  staged.add(out);
}

}  // namespace talus::pipeline
