#include "storage/lammps_input.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "storage/errors.hpp"

namespace chute::storage {

using experiments::lammps_number;

std::string lammps_input_text(const experiments::LammpsModel& m, const LammpsInputOptions& o) {
  const experiments::LammpsContact law = experiments::lammps_contact(m.contact);
  const double beta = law.beta, tsuji = law.tsuji;
  const std::string& contact = law.keywords;

  std::string s;
  s += "# in.chute: Chute's contact model and chute geometry for LAMMPS (29 Sep 2021, GRANULAR).\n";
  s += "# Written by `chute export-lammps`; run with `lmp -in in.chute` next to " + o.data_file +
       ".\n";
  s += "#\n";
  s += "# - Contact history (tangential springs) does not travel in a data file: this run starts\n";
  s += "#   with fresh contacts, as a Chute run started from the same file does.\n";
  s += "# - LAMMPS's setup computes forces without advancing the springs, like Chute's\n";
  s += "#   Simulation::evaluate_forces(); after it both integrate velocity Verlet (nve/sphere).\n";
  s += "# - damping tsuji " + lammps_number(tsuji) + " makes LAMMPS's Tsuji polynomial return\n";
  s += "#   " + lammps_number(experiments::tsuji_alpha_pair(tsuji)) + " (pair) and " +
       lammps_number(experiments::tsuji_alpha_wall(tsuji)) + " (wall/gran),\n";
  s += "#   Chute's beta(e) = -2 ln e / sqrt(pi^2 + ln^2 e) = " + lammps_number(beta) +
       " for e = " + lammps_number(m.contact.restitution) + ".\n";
  s += "# - Keep ONE run command: this LAMMPS's fix wall/gran re-applies the Tsuji polynomial\n";
  s += "#   to its damping at every run (init), so a second run has the wrong floor damping.\n";
  s += "# - fix wall/gran applies torque with the arm r; Chute uses r - delta/2 as for pairs.\n";
  s += "#   Only mobile spheres touching the floor feel it (none, above a complete base).\n";
  s += "# - Numbers are literal %.17g: equal-style variables would round them to 15 digits.\n";
  s += "\n";
  s += "variable steps index " + std::to_string(o.steps) + "\n";
  s += "variable data index " + o.data_file + "\n";
  s += "variable thermo_every index " + std::to_string(o.thermo_every) + "\n";
  s += "variable dump_every index " + std::to_string(o.dump_every) + "\n";
  s += "variable dump_file index " + o.dump_file + "\n";
  s += "\n";
  s += "units lj\n";
  s += "atom_style sphere\n";
  s += "dimension 3\n";
  s += "# periodic in x and y; z open: fixed bottom below the base, shrink-wrapped top\n";
  s += "boundary p p fm\n";
  s += "newton on\n";
  s += "comm_modify vel yes\n";
  s += "read_data ${data}\n";
  s += "\n";
  s += "# types: 1 fine, 2 coarse, 3 fine base, 4 coarse base\n";
  s += "group base type 3 4\n";
  s += "group mobile subtract all base\n";
  s += "\n";
  s += "pair_style granular\n";
  s += "pair_coeff * * " + contact + "\n";
  s += "neighbor " + lammps_number(o.skin) + " bin\n";
  s += "neigh_modify delay 0 every 1 check yes exclude group base base\n";
  s += "timestep " + lammps_number(m.dt) + "\n";
  s += "\n";
  s += "# Per-step force order as in Chute: contacts, then the floor, then gravity.\n";
  s += "fix integrate mobile nve/sphere\n";
  if (m.wall_z)
    s += "fix floor mobile wall/gran granular " + contact + " zplane " + lammps_number(*m.wall_z) +
         " NULL\n";
  // LAMMPS's chute style is g (sin theta, 0, -cos theta), Chute's convention.
  s += "fix gravity mobile gravity 1.0 chute " + lammps_number(m.angle_deg) + "\n";
  s += "fix base base freeze\n";
  s += "\n";
  s += "compute translational mobile ke\n";
  s += "compute rotational mobile erotate/sphere\n";
  s += "variable kinetic equal c_translational+c_rotational\n";
  s += "thermo_style custom step atoms v_kinetic cpu\n";
  s += "thermo_modify norm no\n";
  s += "thermo ${thermo_every}\n";
  s += "if \"${dump_every} > 0\" then &\n";
  s += "  \"dump state all custom ${dump_every} ${dump_file} id type radius x y z vx vy vz "
       "omegax omegay omegaz fx fy fz tqx tqy tqz\" &\n";
  s += "  \"dump_modify state format float %.17g sort id\"\n";
  s += "run ${steps}\n";
  if (!o.final_data.empty()) s += "write_data " + o.final_data + "\n";
  return s;
}

void write_lammps_input(const std::filesystem::path& path, const experiments::LammpsModel& model,
                        const LammpsInputOptions& options) {
  const std::string text = lammps_input_text(model, options);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) throw StorageError(path.string() + ": cannot write the LAMMPS input");
}

}  // namespace chute::storage
