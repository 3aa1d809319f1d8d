// Checkpoint files (include/dembond/checkpoint.hpp, docs/reliability.md): the header, the
// sections, the atomic write, and the state of the World and the Simulation.
#include "dembond/checkpoint.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <fstream>
#include <sstream>
#include <tuple>
#include <type_traits>
#include <variant>

#include "dembond/output.hpp"
#include "dembond/scenario.hpp"
#include "dembond/simulation.hpp"
#include "dembond/world.hpp"
#include "engine/fast_path.hpp"
#include "neighbors/neighbor_list.hpp"

#ifndef DEMBOND_VERSION
#define DEMBOND_VERSION "unknown"
#endif

namespace dembond {

namespace fs = std::filesystem;

namespace {
std::uint64_t fnv1a(const std::string& s, std::uint64_t h = 0xcbf29ce484222325ull) {
    for (unsigned char c : s) {
        h ^= c;
        h *= 0x100000001b3ull;
    }
    return h;
}
}  // namespace

const char* dembond_version() { return DEMBOND_VERSION; }

void CheckpointReader::fail() const {
    throw CheckpointError(fmt::format("the checkpoint's {} section ends early: it was written by another layout", what_));
}

void CheckpointReader::finish() const {
    if (pos_ != data_.size())
        throw CheckpointError(fmt::format("the checkpoint's {} section has {} bytes left over: it was written by another layout",
                                          what_, data_.size() - pos_));
}

CheckpointReader Checkpoint::read(const std::string& name) const {
    const auto it = in_.find(name);
    if (it == in_.end()) throw CheckpointError(fmt::format("the checkpoint has no {} section", name));
    return CheckpointReader(it->second, name);
}

std::string Checkpoint::encode(std::uint64_t fingerprint) const {
    CheckpointWriter payload;
    payload.put(static_cast<std::uint32_t>(out_.size()));
    for (const auto& [name, w] : out_) {
        payload.put(name);
        payload.put(w.data());
    }
    CheckpointWriter head;
    for (char c : kCheckpointMagic) head.put(c);
    head.put(kCheckpointFormat);
    head.put(std::string(dembond_version()));
    head.put(fingerprint);
    head.put(static_cast<std::uint64_t>(payload.data().size()));
    head.put(fnv1a(payload.data()));
    return head.data() + payload.data();
}

Checkpoint Checkpoint::decode(const std::string& bytes, std::uint64_t fingerprint, const std::string& file) {
    auto error = [&](const std::string& why) { return CheckpointError(fmt::format("{}: {}", file, why)); };
    if (bytes.size() < 12 || bytes.compare(0, 8, kCheckpointMagic, 8) != 0) throw error("not a dembond checkpoint");
    CheckpointReader head(bytes.substr(8), "header");
    Checkpoint c;
    try {
        const auto format = head.get<std::uint32_t>();
        if (format != kCheckpointFormat)
            throw error(fmt::format("checkpoint format {}, this dembond reads format {}: run the scenario again",
                                    format, kCheckpointFormat));
        const auto version = head.get<std::string>();
        // a damaged version field is not quoted: it printed its raw bytes into the message
        const bool text = version.size() <= 64 && std::all_of(version.begin(), version.end(), [](char ch) {
            return ch >= 0x20 && ch < 0x7F;
        });
        if (!text) throw error("corrupt: the dembond version it names is not text");
        if (version != dembond_version())
            throw error(fmt::format("written by dembond {}, this is dembond {}: a checkpoint resumes only with the "
                                    "version that wrote it; run the scenario again",
                                    version, dembond_version()));
        const auto saved = head.get<std::uint64_t>();
        if (saved != fingerprint)
            throw error("written for another scenario: the scenario file, a file it extends, a --set line or the "
                        "packing file differs from the run that wrote it");
        const auto length = head.get<std::uint64_t>();
        const auto checksum = head.get<std::uint64_t>();
        const std::size_t header_size = 8 + 4 + 8 + version.size() + 8 + 8 + 8;
        if (bytes.size() - header_size != length)
            throw error(fmt::format("corrupt: {} payload bytes, the header says {}", bytes.size() - header_size, length));
        const std::string payload = bytes.substr(header_size);
        if (fnv1a(payload) != checksum) throw error("corrupt: the checksum does not match");
        CheckpointReader in(payload, "payload");
        const auto sections = in.get<std::uint32_t>();
        for (std::uint32_t k = 0; k < sections; ++k) {
            const auto name = in.get<std::string>();
            c.in_[name] = in.get<std::string>();
        }
        in.finish();
    } catch (const CheckpointError& e) {
        if (std::string(e.what()).rfind(file, 0) == 0) throw;
        throw error(e.what());
    }
    return c;
}

std::uint64_t scenario_fingerprint(const Scenario& s) {
    std::uint64_t h = fnv1a(s.definition);
    if (s.packing.kind == PackingSpec::Kind::file) {
        std::ifstream in(s.packing.file, std::ios::binary);
        std::ostringstream bytes;
        bytes << in.rdbuf();
        h = fnv1a(bytes.str(), h ^ 0x9E3779B97F4A7C15ull);
    }
    return h;
}

void write_checkpoint(const fs::path& dir, const Checkpoint& checkpoint, std::uint64_t fingerprint) {
    const fs::path path = dir / kCheckpointFile;
    const std::string tmp = path.string() + ".tmp";
    const std::string bytes = checkpoint.encode(fingerprint);
    auto fail = [&](int err) {
        ::unlink(tmp.c_str());
        throw std::runtime_error(fmt::format("cannot write {}: {}", path.string(), output_error_reason(err)));
    };
    const int fd = open_output_file(tmp, O_WRONLY | O_CREAT | O_TRUNC);  // never through a link
    if (fd < 0) fail(errno);
    for (std::size_t done = 0; done < bytes.size();) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            const int err = n < 0 ? errno : EIO;
            ::close(fd);
            fail(err);
        }
        done += static_cast<std::size_t>(n);
    }
    if (::fsync(fd) != 0) {
        const int err = errno;
        ::close(fd);
        fail(err);
    }
    if (::close(fd) != 0) fail(errno);
    if (::rename(tmp.c_str(), path.c_str()) != 0) fail(errno);
    // the rename itself reaches the disk with the folder's entry
    if (const int d = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); d >= 0) {
        (void)::fsync(d);
        ::close(d);
    }
}

bool read_checkpoint(const fs::path& dir, std::uint64_t fingerprint, Checkpoint& out) {
    const fs::path path = dir / kCheckpointFile;
    std::error_code ec;
    const auto status = fs::status(path, ec);
    if (!fs::exists(status)) return false;
    if (!fs::is_regular_file(status)) throw CheckpointError(fmt::format("{}: not a regular file", path.string()));
    std::ifstream in(path, std::ios::binary);
    std::ostringstream bytes;
    if (!in || !(bytes << in.rdbuf()))
        throw CheckpointError(fmt::format("{}: cannot read: {}", path.string(), std::strerror(errno)));
    out = Checkpoint::decode(bytes.str(), fingerprint, path.string());
    return true;
}

// ---- the World ------------------------------------------------------------------------------

namespace {
// The disk material's record is format 3's, whose layout is older than the laws' declaration
// (include/dembond/laws.hpp) and is kept so that checkpoints keep their bytes: wall_kn after
// the shared fields, and Hertz-Mindlin's E and nu not stored (a resumed run takes them, and
// contact_model, from its scenario, which the checkpoint's fingerprint ties to the run).
template <class IO, class DM>
void disk_material(IO& io, DM& m) {
    for (auto* p : {&m.density, &m.kn, &m.ks, &m.friction, &m.damping_ratio, &m.shear_damping_ratio, &m.wall_kn, &m.wall_friction,
                    &m.rolling_friction, &m.rolling_stiffness_factor})
        io(*p);
}
/// Writes (IO of const values) or reads the parameters `specs` of `owner`, in their order: a
/// number as a double, a flag as a bool, a choice as its index in one byte.
template <class IO, class Owner>
void parameter_fields(IO& io, std::span<const ParameterSpec<std::remove_const_t<Owner>>> specs, Owner& owner) {
    for (const auto& p : specs) {
        if (p.number) io(owner.*p.number);
        else if (p.flag) io(owner.*p.flag);
        else if constexpr (std::is_const_v<Owner>) io(static_cast<std::uint8_t>(p.choice.get(owner)));
        else {
            std::uint8_t index = 0;
            io(index);
            p.choice.set(owner, index);
        }
    }
}

template <class> struct EveryLaw;
template <class... Laws> struct EveryLaw<std::variant<Laws...>> { using type = std::tuple<Laws...>; };

// A bond material as checkpoint.bin stores it: the law's model tag (Law::checkpoint_tag), every
// law's parameters in BondLaw's order whichever the law (the laws the material does not hold
// are stored as their defaults), then the shared fields (BondMaterial::parameters). The layout
// of the record from before the law was a variant, so that checkpoints keep their bytes; a
// law added to BondLaw changes it, and kCheckpointFormat is raised with it.
struct BondMaterialRecord {
    std::uint8_t model = 0;
    EveryLaw<BondLaw>::type laws;
    BondMaterial shared;  // its law is not stored: `model` and `laws` say it
};

BondMaterialRecord record_of(const BondMaterial& m) {
    BondMaterialRecord r{std::visit([]<class Law>(const Law&) { return Law::checkpoint_tag; }, m.law), {}, m};
    for_each_bond_law([&]<class Law>(std::type_identity<Law>) { std::get<Law>(r.laws) = law_or_defaults<Law>(m); });
    return r;
}

BondMaterial material_of(const BondMaterialRecord& r) {
    BondMaterial m = r.shared;
    bool known = false;
    std::vector<std::pair<int, std::string>> tags;
    for_each_bond_law([&]<class Law>(std::type_identity<Law>) {
        if (Law::checkpoint_tag == r.model) m.law = std::get<Law>(r.laws), known = true;
        tags.emplace_back(Law::checkpoint_tag, Law::name);
    });
    if (!known) {
        std::sort(tags.begin(), tags.end());
        std::string expected;
        for (std::size_t k = 0; k < tags.size(); ++k)
            expected += fmt::format("{}{} ({})", k == 0 ? "" : k + 1 == tags.size() ? " or " : ", ", tags[k].first,
                                    tags[k].second);
        throw CheckpointError(fmt::format("a bond material has model tag {}: expected {}", int(r.model), expected));
    }
    return m;
}

template <class IO, class Record>
void bond_material(IO& io, Record& r) {
    io(r.model);
    std::apply([&](auto&... laws) {
        (parameter_fields(io, std::remove_cvref_t<decltype(laws)>::parameters(), laws), ...);
    }, r.laws);
    parameter_fields(io, BondMaterial::parameters(), r.shared);
}
// one list of the World's fields for both directions
template <class IO, class W>
void world_fields(IO& io, W& w) {
    io(w.h_reference);
    io(w.velocity_gradient);
    io(w.strain);
    auto& d = w.disks;
    io(d.position); io(d.velocity); io(d.omega); io(d.theta); io(d.force); io(d.moment);
    io(d.radius); io(d.inv_mass); io(d.inv_inertia); io(d.groups);
    io(w.pairs.i); io(w.pairs.j); io(w.pairs.shear_force); io(w.pairs.rolling_moment);
    auto& b = w.bonds;
    io(b.i); io(b.j); io(b.material); io(b.radius); io(b.alpha); io(b.delta); io(b.rest_length); io(b.beta0);
    io(b.breakable); io(b.kn0); io(b.ks0); io(b.kr0); io(b.beta); io(b.shear); io(b.rolling);
    io(b.fn); io(b.fs); io(b.moment);
    auto& f = w.faces;
    io(f.i); io(f.j); io(f.material); io(f.half_width); io(f.rest_length); io(f.kn); io(f.ks); io(f.shear_force);
    io(f.moment);
    io(w.group_names);
    disk_material(io, w.disk_material);
    io(w.wall_shear);
    io(w.time); io(w.step); io(w.dt);
    io(w.bonds_broken); io(w.fracture_work); io(w.surface_work); io(w.damping_work); io(w.friction_work);
    io(w.boundary_work);
}
}  // namespace

void save_world(CheckpointWriter& out, const World& w) {
    auto io = [&](const auto& v) { out.put(v); };
    out.put(w.cell.h());
    out.put(static_cast<std::uint8_t>(w.cell.periodic(0)));
    out.put(static_cast<std::uint8_t>(w.cell.periodic(1)));
    world_fields(io, w);
    out.put(static_cast<std::uint64_t>(w.walls.size()));
    for (const Wall& wall : w.walls) {
        out.put(wall.name); out.put(wall.point); out.put(wall.normal); out.put(wall.velocity);
        out.put(static_cast<std::uint8_t>(wall.active)); out.put(wall.force);
    }
    out.put(static_cast<std::uint64_t>(w.bond_materials.size()));
    for (const BondMaterial& m : w.bond_materials) {
        const BondMaterialRecord r = record_of(m);
        bond_material(io, r);
    }
    out.put(static_cast<std::uint64_t>(w.breaks.size()));
    for (const BreakRecord& r : w.breaks) {
        out.put(r.step); out.put(r.time); out.put(r.i); out.put(r.j); out.put(r.position); out.put(r.mode);
    }
}

void load_world(CheckpointReader& in, World& w) {
    auto io = [&](auto& v) { in.get(v); };
    const auto h = in.get<Mat2>();
    const bool px = in.get<std::uint8_t>() != 0, py = in.get<std::uint8_t>() != 0;
    w.cell = Cell(h, px, py);
    world_fields(io, w);
    w.walls.resize(in.get<std::uint64_t>());
    for (Wall& wall : w.walls) {
        in.get(wall.name); in.get(wall.point); in.get(wall.normal); in.get(wall.velocity);
        wall.active = in.get<std::uint8_t>() != 0;
        in.get(wall.force);
    }
    w.bond_materials.resize(in.get<std::uint64_t>());
    for (BondMaterial& m : w.bond_materials) {
        BondMaterialRecord r;
        bond_material(io, r);
        m = material_of(r);
    }
    w.breaks.resize(in.get<std::uint64_t>());
    for (BreakRecord& r : w.breaks) {
        in.get(r.step); in.get(r.time); in.get(r.i); in.get(r.j); in.get(r.position); in.get(r.mode);
    }
    const std::size_t n = w.disks.position.size();
    for (std::size_t size : {w.disks.velocity.size(), w.disks.omega.size(), w.disks.theta.size(), w.disks.force.size(),
                             w.disks.moment.size(), w.disks.radius.size(), w.disks.inv_mass.size(),
                             w.disks.inv_inertia.size(), w.disks.groups.size()})
        if (size != n) throw CheckpointError("the checkpoint's disk arrays differ in length");
    if (w.pairs.j.size() != w.pairs.i.size() || w.pairs.shear_force.size() != w.pairs.i.size() ||
        w.pairs.rolling_moment.size() != w.pairs.i.size() ||
        w.wall_shear.size() != w.walls.size() * n)
        throw CheckpointError("the checkpoint's pair or wall arrays differ in length");
    const std::size_t nb = w.bonds.i.size();
    for (std::size_t size : {w.bonds.j.size(), w.bonds.material.size(), w.bonds.radius.size(), w.bonds.alpha.size(),
                             w.bonds.delta.size(), w.bonds.rest_length.size(), w.bonds.beta0.size(),
                             w.bonds.breakable.size(), w.bonds.kn0.size(), w.bonds.ks0.size(), w.bonds.kr0.size(),
                             w.bonds.beta.size(), w.bonds.shear.size(), w.bonds.rolling.size(), w.bonds.fn.size(),
                             w.bonds.fs.size(), w.bonds.moment.size()})
        if (size != nb) throw CheckpointError("the checkpoint's bond arrays differ in length");
    const std::size_t nf = w.faces.i.size();
    for (std::size_t size : {w.faces.j.size(), w.faces.material.size(), w.faces.half_width.size(),
                             w.faces.rest_length.size(), w.faces.kn.size(), w.faces.ks.size(),
                             w.faces.shear_force.size(), w.faces.moment.size()})
        if (size != nf) throw CheckpointError("the checkpoint's face arrays differ in length");
    for (std::size_t k = 0; k < nf; ++k)
        if (static_cast<std::size_t>(w.faces.i[k]) >= n || static_cast<std::size_t>(w.faces.j[k]) >= n ||
            static_cast<std::size_t>(w.faces.material[k]) >= w.bond_materials.size())
            throw CheckpointError("the checkpoint's face list names a disk or material past the end");
    for (std::size_t k = 0; k < w.pairs.i.size(); ++k)
        if (static_cast<std::size_t>(w.pairs.i[k]) >= n || static_cast<std::size_t>(w.pairs.j[k]) >= n)
            throw CheckpointError("the checkpoint's pair list names a disk past the packing");
    for (std::size_t k = 0; k < nb; ++k)
        if (static_cast<std::size_t>(w.bonds.i[k]) >= n || static_cast<std::size_t>(w.bonds.j[k]) >= n ||
            static_cast<std::size_t>(w.bonds.material[k]) >= w.bond_materials.size())
            throw CheckpointError("the checkpoint's bond list names a disk or material past the end");
}

// ---- the Simulation's own state ------------------------------------------------------------

void NeighborList::save(CheckpointWriter& out) const {
    out.put(skin_);
    out.put(rebuilds_);
    out.put(reference_fractional_);
    out.put(reference_h_);
    out.put(max_radius_);
}

void NeighborList::load(CheckpointReader& in) {
    in.get(skin_);
    in.get(rebuilds_);
    in.get(reference_fractional_);
    in.get(reference_h_);
    in.get(max_radius_);
}

void Simulation::save_state(CheckpointWriter& out) const {
    save_world(out, world_);
    neighbors_->save(out);
    for (const ServoLoop& loop : cell_loops_) loop.save(out);
    out.put(static_cast<std::uint64_t>(wall_loops_.size()));
    for (const ServoLoop& loop : wall_loops_) loop.save(out);
    out.put(wall_lengths_);
    out.put(stress_.contact);
    out.put(stress_.bond);
    out.put(static_cast<std::uint64_t>(touching_));
}

void Simulation::load_state(CheckpointReader& in) {
    load_world(in, world_);
    neighbors_->load(in);
    for (ServoLoop& loop : cell_loops_) loop.load(in);
    if (in.get<std::uint64_t>() != wall_loops_.size())
        throw CheckpointError("the checkpoint's stage controls other walls than the scenario's");
    for (ServoLoop& loop : wall_loops_) loop.load(in);
    in.get(wall_lengths_);
    if (wall_lengths_.size() != wall_loops_.size()) throw CheckpointError("the checkpoint's wall lengths do not match");
    in.get(stress_.contact);
    in.get(stress_.bond);
    touching_ = static_cast<std::size_t>(in.get<std::uint64_t>());
    if (world_.disks.size() != prescribed_.size())
        throw CheckpointError("the checkpoint's packing has another number of disks than the run's");
    if (!neighbors_->tracks(world_)) throw CheckpointError("the checkpoint's neighbour list does not match its disks");
    bond_broken_.assign(world_.bonds.size(), 0);
    path_->invalidate();  // the fast path's ranges and caches are derived again from the lists
}

}  // namespace dembond
