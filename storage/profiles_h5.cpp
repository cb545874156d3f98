// The profile file's writer: created or reopened, appended to sample by sample, given its
// summary, and rewritten canonically at the end (storage/profiles_h5.hpp).
#include "storage/profiles_h5.hpp"

#include <utility>

#include "storage/h5_handles.hpp"
#include "storage/profiles_columns.hpp"
#include "storage/profiles_schema.hpp"
#include "storage/profiles_summary.hpp"

namespace chute::storage {

using namespace h5;

struct ProfilesWriter::Impl : Layout {
  std::optional<double> reference;
};

ProfilesWriter::ProfilesWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ProfilesWriter::ProfilesWriter(ProfilesWriter&&) noexcept = default;
ProfilesWriter& ProfilesWriter::operator=(ProfilesWriter&&) noexcept = default;
ProfilesWriter::~ProfilesWriter() = default;

ProfilesWriter ProfilesWriter::create(const std::filesystem::path& path, const ProfilesMeta& meta) {
  return naming(path, [&] {
    auto impl = std::make_unique<Impl>();
    impl->path = path;
    impl->set_meta(meta);
    impl->create_layout();
    impl->flush();
    return ProfilesWriter(std::move(impl));
  });
}

ProfilesWriter ProfilesWriter::open(const std::filesystem::path& path) {
  return naming(path, [&] {
    auto impl = std::make_unique<Impl>();
    impl->path = path;
    impl->open_layout();
    if (exists(impl->file, "summary")) {
      throw ProfilesError("open: " + path.string() +
                          " already has a summary; use resume() to drop it");
    }
    if (impl->profiles > 0) {
      double first = ex::kNaN;
      read_rows(open_dataset(impl->file, "series/segregation_index"), H5T_NATIVE_DOUBLE, 0, 1,
                &first);
      impl->reference = first;
    }
    return ProfilesWriter(std::move(impl));
  });
}

ProfilesWriter ProfilesWriter::resume(const std::filesystem::path& path,
                                      std::uint64_t checkpoint_step) {
  return naming(path, [&] {
    truncate_profiles(path, checkpoint_step);
    return open(path);
  });
}

void ProfilesWriter::append_profile(const ex::TimedProfile& sample) {
  return naming(impl_->path, [&] {
    impl_->append_profiles({sample});
    if (!impl_->reference) impl_->reference = sample.segregation.index;
    impl_->flush();
  });
}

void ProfilesWriter::append_kinetic_energy(const ex::KineticEnergySample& sample) {
  return naming(impl_->path, [&] {
    impl_->append_energies({sample});
    impl_->flush();
  });
}

void ProfilesWriter::write_summary(const ex::RunSummary& summary) {
  return naming(impl_->path, [&] {
    if (exists(impl_->file, "summary")) throw ProfilesError("write_summary: summary exists");
    write_summary_group(impl_->file, summary);
    impl_->flush();
  });
}

const ProfilesMeta& ProfilesWriter::meta() const {
  return impl_->meta;
}
std::size_t ProfilesWriter::profile_count() const {
  return impl_->profiles;
}
std::size_t ProfilesWriter::kinetic_energy_count() const {
  return impl_->energies;
}
std::optional<double> ProfilesWriter::segregation_reference() const {
  return impl_->reference;
}

void ProfilesWriter::finalize() {
  return naming(impl_->path, [&] {
    impl_->close_all();
    rewrite(impl_->path, std::nullopt, true);
  });
}

void ProfilesWriter::close() {
  return naming(impl_->path, [&] { impl_->close_all(); });
}

void write_profiles(const std::filesystem::path& path, const ProfilesData& data) {
  return naming(path, [&] {
    const std::filesystem::path tmp = temporary_name(path);
    RemoveUnlessPublished guard(tmp);
    {
      Layout w;
      w.path = tmp;
      w.set_meta(data.meta);
      w.create_layout();
      w.append_profiles(data.profiles);
      w.append_energies(data.kinetic_energy);
      if (data.summary) write_summary_group(w.file, *data.summary);
      w.close_all();
    }
    publish(tmp, path);
    guard.published();
  });
}

void truncate_profiles(const std::filesystem::path& path, std::uint64_t keep_through_step) {
  return naming(path, [&] { rewrite(path, keep_through_step, false); });
}

}  // namespace chute::storage
