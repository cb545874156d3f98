// Particle snapshots that OVITO opens directly: LAMMPS "dump custom" text or extended XYZ,
// full precision (17 significant digits, so every double reads back to the same bits),
// optionally zstd-compressed.
//
// LAMMPS dump: ITEM: TIME (the sample's flow time, as `dump_modify time yes` writes it),
// ITEM: TIMESTEP (the engine step), then columns id type species frozen radius mass x y z
// vx vy vz omegax omegay omegaz ix iy, with BOX BOUNDS pp pp ff (periodic x, y; z from the
// lowest to the highest particle surface). type = 1 + species + 2 * frozen: 1 mobile fine,
// 2 mobile coarse, 3 frozen fine, 4 frozen coarse (the colouring of the paper's Fig. 1).
// Extended XYZ: Lattice/Origin of the same box, pbc="T T F", Time and Timestep in the
// comment line and Properties=id:I:1:species:I:1:radius:R:1:pos:R:3:velo:R:3:
// omega:R:3:mass:R:1:frozen:I:1 (OVITO reads species as the particle type).
// Particles are written in id order whatever the engine's memory order.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/state.hpp"

namespace chute::storage {

enum class SnapshotFormat { lammps_dump, extended_xyz };

struct SnapshotOptions {
  SnapshotFormat format = SnapshotFormat::lammps_dump;
  bool compress = false;  // zstd; OVITO reads the uncompressed files, `zstd -d` first
  int zstd_level = 3;
  bool include_frozen = true;  // the base is part of the picture (paper Fig. 1)
};

// "dump" or "xyz" (the manifest's snapshot_format); throws std::invalid_argument.
SnapshotFormat parse_snapshot_format(const std::string& name);

// The snapshot text.
std::string format_snapshot(const core::Particles& particles, const core::Box& box,
                            std::uint64_t step, double time, const SnapshotOptions& options);

// A file name that sorts by step: snapshot.<12-digit step>.dump|xyz[.zst]
std::string snapshot_file_name(std::uint64_t step, const SnapshotOptions& options);

// Writes the snapshot to `path` (one zstd frame with content size and checksum when
// options.compress) through storage::TempFile, so a killed run never leaves a truncated
// snapshot. Throws StorageError on I/O failure.
void write_snapshot(const std::filesystem::path& path, const core::Particles& particles,
                    const core::Box& box, std::uint64_t step, double time,
                    const SnapshotOptions& options);

}  // namespace chute::storage
