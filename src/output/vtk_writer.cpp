// Snapshots as VTK XML PolyData (docs/output-format.md), four datasets per frame listed in
// snapshots.pvd: the disks (vertices with point data), the intact bonds and the contact
// network (lines with cell data) and the periodic cell's outline.
//
// Binary (the default): each array's bytes compressed with zlib into VTK's appended raw
// section, with the UInt64 block header of vtkZLibDataCompressor (number of blocks, block size,
// size of the last partial block or 0, then each block's compressed size), as ParaView's
// vtkXMLPolyDataReader expects. Floating-point arrays are Float32 there (a frame's bulk: the
// 7 significant digits of a picture; the run's exact state is in checkpoint.bin) and the
// FieldData stays ASCII Float64 (a few numbers a script reads with any XML parser). ASCII
// (`[output] vtk_format = "ascii"`): every array inline as text, Float64 with 10 digits.
#include <fmt/format.h>
#include <zlib.h>

#include <array>
#include <bit>
#include <cmath>
#include <stdexcept>

#include "contact/contact_laws.hpp"
#include "dembond/output.hpp"

namespace dembond {

namespace {

static_assert(std::endian::native == std::endian::little, "the binary VTK frames are written LittleEndian");

template <class... Args>
void append(std::string& text, fmt::format_string<Args...> format, Args&&... args) {
    fmt::format_to(std::back_inserter(text), format, std::forward<Args>(args)...);
}

/// One named DataArray: real (Float64 in ASCII, Float32 in binary) or Int32 values, `components` per tuple.
struct Array {
    std::string name;
    int components = 1;
    bool integer = false;            ///< the values are `whole`, else `real`
    bool geometry = false;           ///< positions and radii: every bit of Float32 (others are rounded, kFieldBits)
    std::vector<double> real;
    std::vector<std::int32_t> whole;
    std::size_t values() const { return integer ? whole.size() : real.size(); }
};

Array reals(std::string name, int components) { return Array{std::move(name), components, false, false, {}, {}}; }
Array geometry(std::string name, int components) { return Array{std::move(name), components, false, true, {}, {}}; }
Array integers(std::string name) { return Array{std::move(name), 1, true, false, {}, {}}; }

// Binary frames keep the field arrays (velocities, forces, damage, ...) to 12 significant bits,
// a relative error of at most 2^-12 = 2.4e-4, far below what a colour map or a glyph shows: the
// low 12 bits of each Float32 are then zero and zlib stores them in almost nothing, which makes
// a frame about a fifth smaller than with every bit (docs/output-format.md). Positions and
// radii keep all 24 bits (a glyph's place and size must not move by a pixel at any zoom). The
// exact state is checkpoint.bin.
constexpr int kFieldBits = 12;  // significant bits kept, the leading one included

/// `value` to the nearest Float32 with `bits` significant bits (ties away from zero; a carry into
/// the exponent gives the next power of two, as it should). Zero, infinities and NaN pass through.
float round_significand(float value, int bits) {
    const int dropped = 24 - bits;
    auto u = std::bit_cast<std::uint32_t>(value);
    if ((u & 0x7f800000u) == 0x7f800000u) return value;
    u += 1u << (dropped - 1);
    u &= ~((1u << dropped) - 1u);
    return std::bit_cast<float>(u);
}

/// A 2D vector as VTK's three components (z = 0).
void push(Array& a, Vec2 v) { a.real.insert(a.real.end(), {v.x, v.y, 0.0}); }

/// One PolyData piece: points, vertex cells (one point each) and line cells (polylines).
struct PolyData {
    std::vector<Vec2> points;
    std::size_t verts = 0;                      ///< vertex k is point k
    std::vector<std::int32_t> line_points;      ///< connectivity of the lines
    std::vector<std::int32_t> line_ends;        ///< offsets: one past each line's last point
    std::vector<Array> point_data, cell_data;
    std::string field_data;                     ///< the <FieldData> element (ASCII)
};

/// Appends `bytes` to `blob` as one compressed array of VTK's appended section.
void append_compressed(std::string& blob, const void* data, std::size_t bytes) {
    constexpr std::size_t kBlock = 32768;  // vtkZLibDataCompressor's default block size
    const std::size_t blocks = (bytes + kBlock - 1) / kBlock;
    std::vector<std::uint64_t> header{blocks, kBlock, bytes % kBlock};
    std::string compressed;
    for (std::size_t b = 0; b < blocks; ++b) {
        const std::size_t size = std::min(kBlock, bytes - b * kBlock);
        uLongf out = compressBound(static_cast<uLong>(size));
        const std::size_t at = compressed.size();
        compressed.resize(at + out);
        // level 6, zlib's default: the files are a third of level 1's size at twice the time, far below a step's
        if (compress2(reinterpret_cast<Bytef*>(compressed.data() + at), &out,
                      static_cast<const Bytef*>(data) + b * kBlock, static_cast<uLong>(size), 6) != Z_OK)
            throw std::runtime_error("zlib could not compress a snapshot array");
        compressed.resize(at + out);
        header.push_back(out);
    }
    blob.append(reinterpret_cast<const char*>(header.data()), header.size() * sizeof(std::uint64_t));
    blob += compressed;
}

class Encoder {
public:
    explicit Encoder(VtkFormat format) : binary_(format == VtkFormat::binary) {}

    std::string file(const PolyData& p) {
        std::string x = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\"";
        if (binary_) x += " header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\"";
        x += ">\n<PolyData>\n" + p.field_data;
        append(x, "<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
               p.points.size(), p.verts, p.line_ends.size());
        Array points = geometry("", 3);
        for (Vec2 v : p.points) push(points, v);
        x += "<Points>\n" + array(points) + "</Points>\n";
        x += "<PointData>\n";
        for (const Array& a : p.point_data) x += array(a);
        x += "</PointData>\n<CellData>\n";
        for (const Array& a : p.cell_data) x += array(a);
        x += "</CellData>\n";
        Array connectivity = integers("connectivity"), offsets = integers("offsets");
        for (std::size_t k = 0; k < p.verts; ++k) {
            connectivity.whole.push_back(static_cast<std::int32_t>(k));
            offsets.whole.push_back(static_cast<std::int32_t>(k + 1));
        }
        x += "<Verts>\n" + array(connectivity) + array(offsets) + "</Verts>\n";
        connectivity.whole = p.line_points;
        offsets.whole = p.line_ends;
        x += "<Lines>\n" + array(connectivity) + array(offsets) + "</Lines>\n</Piece>\n</PolyData>\n";
        if (binary_) x += "<AppendedData encoding=\"raw\">\n_" + blob_ + "\n</AppendedData>\n";
        x += "</VTKFile>\n";
        return x;
    }

private:
    std::string array(const Array& a) {
        const bool integer = a.integer;
        std::string x = fmt::format("<DataArray type=\"{}\"", integer ? "Int32" : binary_ ? "Float32" : "Float64");
        if (!a.name.empty()) append(x, " Name=\"{}\"", a.name);
        if (a.components != 1) append(x, " NumberOfComponents=\"{}\"", a.components);
        if (binary_) {
            append(x, " format=\"appended\" offset=\"{}\"/>\n", blob_.size());
            if (integer) {
                append_compressed(blob_, a.whole.data(), a.whole.size() * sizeof(std::int32_t));
            } else {
                std::vector<float> single(a.real.begin(), a.real.end());
                if (!a.geometry)
                    for (float& v : single) v = round_significand(v, kFieldBits);
                append_compressed(blob_, single.data(), single.size() * sizeof(float));
            }
            return x;
        }
        x += " format=\"ascii\">\n";
        for (std::size_t k = 0; k < a.values(); ++k) {
            x += integer ? std::to_string(a.whole[k]) : format_number(a.real[k]);
            x += (k + 1) % a.components == 0 ? '\n' : ' ';
        }
        return x + "</DataArray>\n";
    }

    bool binary_;
    std::string blob_;  ///< the appended section, after its '_'
};

/// Lines between the centres of pairs of disks (the bonds, the contact network). A pair whose
/// stored (wrapped) positions lie on opposite sides of a periodic boundary is drawn as two
/// halves, one from each centre towards the other's nearest image, ending on the boundary's
/// two sides at the pair's midpoint images: no line crosses the cell. `source[c]`: the pair of line c.
struct PairLines {
    PolyData data;
    std::vector<std::size_t> source;

    PairLines(const World& w, const std::vector<std::int32_t>& first, const std::vector<std::int32_t>& second) {
        const auto& x = w.disks.position;
        data.points = x;
        for (std::size_t k = 0; k < first.size(); ++k) {
            const std::int32_t i = first[k], j = second[k];
            const Vec2 stored = x[j] - x[i];
            const Vec2 d = w.cell.minimum_image(stored);
            // the difference of the two is 0 up to rounding, or a cell vector, far longer than d
            // (pairs are closer than half the cell's width)
            if (norm2(stored - d) <= norm2(d)) {
                line(i, j, k);
                continue;
            }
            const auto half_i = static_cast<std::int32_t>(data.points.size());
            data.points.push_back(x[i] + 0.5 * d);
            data.points.push_back(x[j] - 0.5 * d);
            line(i, half_i, k);
            line(half_i + 1, j, k);
        }
    }
    /// A cell array from per-pair values.
    Array cells(std::string name, const std::vector<double>& per_pair) const {
        Array a = reals(std::move(name), 1);
        for (std::size_t s : source) a.real.push_back(per_pair[s]);
        return a;
    }
    Array cells(std::string name, const std::vector<std::int32_t>& per_pair) const {
        Array a = integers(std::move(name));
        for (std::size_t s : source) a.whole.push_back(per_pair[s]);
        return a;
    }

private:
    void line(std::int32_t a, std::int32_t b, std::size_t pair) {
        data.line_points.insert(data.line_points.end(), {a, b});
        data.line_ends.push_back(static_cast<std::int32_t>(data.line_points.size()));
        source.push_back(pair);
    }
};

/// A touching pair's spring forces (no dashpots): its law's one definition evaluated at zero
/// rates and time step, on a copy of its shear history.
ContactForce contact_spring_force(const DiskMaterial& m, double overlap, double ri, double rj, double shear_history) {
    double unused_dissipated = 0.0, unused_friction = 0.0;
    return visit_contact_law(m.contact_model, [&]<class Law>() {
        // no damping: the springs alone
        return Law::template evaluate<false>(Law::pass(m, 0.0), ContactPoint{overlap, effective_radius(ri, rj)},
                                             shear_history, unused_dissipated, unused_friction);
    });
}

std::string field_data(const World& w) {
    const Mat2& h = w.cell.h();
    std::string x = "<FieldData>\n";
    append(x, "<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>\n",
           format_number(w.time));
    append(x, "<DataArray type=\"Float64\" Name=\"cell_h\" NumberOfTuples=\"4\" format=\"ascii\">{} {} {} {}</DataArray>\n",
           format_number(h.xx), format_number(h.xy), format_number(h.yx), format_number(h.yy));
    append(x, "<DataArray type=\"Int32\" Name=\"periodic\" NumberOfTuples=\"2\" format=\"ascii\">{} {}</DataArray>\n",
           w.cell.periodic(0) ? 1 : 0, w.cell.periodic(1) ? 1 : 0);
    append(x, "<DataArray type=\"Int64\" Name=\"step\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>\n</FieldData>\n",
           w.step);
    return x;
}

PolyData disks_data(const World& w, const std::vector<Vec2>& displacement) {
    const DiskArrays& d = w.disks;
    const std::size_t n = d.size();
    const Clusters clusters = find_clusters(w);
    PolyData p;
    p.points = d.position;
    p.verts = n;
    Array radius = geometry("radius", 1), velocity = reals("velocity", 3), fluctuation = reals("velocity_fluctuation", 3);
    Array omega = reals("omega", 1), force = reals("force", 3), moment = reals("moment", 1);
    Array moved = reals("displacement", 3), cluster = integers("cluster"), id = integers("id");
    for (std::size_t k = 0; k < n; ++k) {
        radius.real.push_back(d.radius[k]);
        push(velocity, d.velocity[k] + w.velocity_gradient * d.position[k]);
        push(fluctuation, d.velocity[k]);  // the stored velocity is the fluctuation (world.hpp)
        omega.real.push_back(d.omega[k]);
        push(force, d.force[k]);
        moment.real.push_back(d.moment[k]);
        push(moved, displacement[k]);
        cluster.whole.push_back(clusters.id[k]);
        id.whole.push_back(static_cast<std::int32_t>(k));
    }
    p.point_data = {radius, velocity, fluctuation, omega, force, moment, moved, cluster, id};
    return p;
}

PolyData bonds_data(const World& w) {
    const BondArrays& b = w.bonds;
    PairLines lines(w, b.i, b.j);
    std::vector<double> cracked(b.size()), intact(b.size());
    std::vector<std::int32_t> index(b.size());
    for (std::size_t k = 0; k < b.size(); ++k) {
        cracked[k] = b.alpha[k] > 0 ? b.beta[k] / b.alpha[k] : 0.0;
        intact[k] = 1.0 - cracked[k];
        index[k] = static_cast<std::int32_t>(k);
    }
    lines.data.cell_data = {lines.cells("bond", index), lines.cells("i", b.i), lines.cells("j", b.j),
                            lines.cells("beta_over_alpha", cracked), lines.cells("intact_fraction", intact),
                            lines.cells("fn", b.fn), lines.cells("fs", b.fs), lines.cells("moment", b.moment)};
    return std::move(lines.data);
}

/// The force network: every intact bond, then every touching pair, with its forces on the
/// second disk along the normal (tension positive) and the shear direction.
PolyData network_data(const World& w) {
    const BondArrays& b = w.bonds;
    const DiskArrays& d = w.disks;
    std::vector<std::int32_t> first(b.i), second(b.j), bonded(b.size(), 1);
    std::vector<double> fn(b.fn), fs(b.fs);
    for (std::size_t k = 0; k < w.pairs.size(); ++k) {
        const std::int32_t i = w.pairs.i[k], j = w.pairs.j[k];
        const double overlap = d.radius[i] + d.radius[j] - norm(w.cell.minimum_image(d.position[j] - d.position[i]));
        if (overlap <= 0.0) continue;
        const ContactForce f = contact_spring_force(w.disk_material, overlap, d.radius[i], d.radius[j], w.pairs.shear_force[k]);
        first.push_back(i), second.push_back(j), bonded.push_back(0);
        fn.push_back(f.normal == 0.0 ? 0.0 : -f.normal);  // the law's repulsion is a compression
        fs.push_back(f.shear);
    }
    std::vector<double> magnitude(fn.size());
    for (std::size_t k = 0; k < fn.size(); ++k) magnitude[k] = std::hypot(fn[k], fs[k]);
    PairLines lines(w, first, second);
    lines.data.cell_data = {lines.cells("bonded", bonded), lines.cells("fn", fn), lines.cells("fs", fs),
                            lines.cells("magnitude", magnitude)};
    return std::move(lines.data);
}

/// The cell's outline: one closed polyline through its four corners.
PolyData cell_data(const World& w) {
    const Mat2& h = w.cell.h();
    const Vec2 a{h.xx, h.yx}, b{h.xy, h.yy};  // the cell vectors: the columns of h
    PolyData p;
    p.points = {Vec2{0.0, 0.0}, a, a + b, b};
    p.line_points = {0, 1, 2, 3, 0};
    p.line_ends = {5};
    return p;
}

}  // namespace

VtkFormat parse_vtk_format(const std::string& name) {
    if (name == "binary") return VtkFormat::binary;
    if (name == "ascii") return VtkFormat::ascii;
    throw std::invalid_argument(fmt::format("unknown VTK format \"{}\": expected \"binary\" or \"ascii\"", name));
}

SnapshotWriter::SnapshotWriter(const std::filesystem::path& run_dir, VtkFormat format)
    : dir_(run_dir / "snapshots"), pvd_(run_dir / "snapshots.pvd"), format_(format) {
    std::filesystem::create_directories(dir_);
}

void SnapshotWriter::follow(const World& w) {
    const auto& x = w.disks.position;
    if (last_.size() != x.size()) return;  // before the first frame
    // A step moves a disk far less than half the cell, so the minimum image of its change of
    // position removes a wrap. Most steps wrap no disk: a change shorter than a quarter of the
    // cell's narrowest width is the motion itself (the test is 20 times cheaper than the image).
    const Mat2& h = w.cell.h();
    const double widest = std::max(std::hypot(h.xx, h.yx), std::hypot(h.xy, h.yy));
    const double quarter = widest > 0.0 ? 0.25 * w.cell.area() / widest : 0.0;
    // Whether any disk may have wrapped, then the changes added: loops over the coordinates as
    // one array of doubles, which vectorise (a loop taking the image of the rare wrapped disk
    // did not: it was 7 % of a 244-disk run). A change below an eighth of the width in each
    // coordinate is below a quarter in their sum, so the fast loop is the per-disk test's result.
    static_assert(sizeof(Vec2) == 2 * sizeof(double), "a Vec2 is its two coordinates");
    const std::size_t n = x.size();
    if (n == 0) return;
    const double* __restrict now = &x.data()->x;
    double* __restrict last = &last_.data()->x;
    double* __restrict moved = &displacement_.data()->x;
    const double eighth = 0.5 * quarter;
    int far = 0;
    for (std::size_t c = 0; c < 2 * n; ++c) far |= !(std::abs(now[c] - last[c]) < eighth);
    if (!far) {
        for (std::size_t c = 0; c < 2 * n; ++c) {
            moved[c] += now[c] - last[c];
            last[c] = now[c];
        }
        return;
    }
    for (std::size_t k = 0; k < n; ++k) {
        const Vec2 d = x[k] - last_[k];
        displacement_[k] += std::abs(d.x) + std::abs(d.y) < quarter ? d : w.cell.minimum_image(d);
        last_[k] = x[k];
    }
}

void SnapshotWriter::require_listed_frames() const {
    for (std::size_t k = 0; k < files_.size(); ++k)
        for (const char* kind : {"frame", "bonds", "contacts", "cell"}) {
            const std::string name = fmt::format("{}_{:05d}.vtp", kind, k);
            std::error_code ec;
            if (!std::filesystem::is_regular_file(dir_ / name, ec))
                throw std::runtime_error(fmt::format("cannot resume: the checkpoint lists the snapshot {}, which is not there "
                                                     "(was snapshots/ removed?); run the scenario again without --resume",
                                                     (dir_ / name).string()));
        }
}

void SnapshotWriter::write(const World& w) {
    follow(w);
    if (last_.size() != w.disks.size()) {  // the first frame (or the disks changed): displacements start here
        last_ = w.disks.position;
        displacement_.assign(last_.size(), Vec2{});
    }
    const std::string fields = field_data(w);
    const std::string number = fmt::format("{:05d}", frames());
    std::array<std::pair<const char*, PolyData>, 4> datasets{{{"frame", disks_data(w, displacement_)},
                                                              {"bonds", bonds_data(w)},
                                                              {"contacts", network_data(w)},
                                                              {"cell", cell_data(w)}}};
    std::vector<std::string> names;
    for (auto& [kind, data] : datasets) {
        data.field_data = fields;
        const std::string name = fmt::format("{}_{}.vtp", kind, number);
        write_file_atomically(dir_ / name, Encoder(format_).file(data));
        names.push_back(name);
    }
    times_.push_back(w.time);
    files_.push_back("snapshots/" + names.front());
    // the collection: one part per dataset (ParaView shows them as the blocks of one source)
    std::string pvd = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\">\n<Collection>\n";
    for (std::size_t k = 0; k < times_.size(); ++k)
        for (std::size_t part = 0; part < datasets.size(); ++part) {
            const std::string file = part == 0 ? files_[k] : fmt::format("snapshots/{}_{:05d}.vtp", datasets[part].first, k);
            append(pvd, "<DataSet timestep=\"{}\" part=\"{}\" name=\"{}\" file=\"{}\"/>\n", format_number(times_[k]), part,
                   part == 0 ? "disks" : datasets[part].first, file);
        }
    pvd += "</Collection>\n</VTKFile>\n";
    write_file_atomically(pvd_, pvd);
}

}  // namespace dembond
