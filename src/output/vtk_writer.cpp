// Snapshots as VTK XML PolyData (ASCII), readable by ParaView and by any XML parser:
// disks are vertices with point data, intact bonds are lines with cell data.
#include <fmt/format.h>

#include "dembond/output.hpp"

namespace dembond {

namespace {
template <class... Args>
void append(std::string& text, fmt::format_string<Args...> format, Args&&... args) {
    fmt::format_to(std::back_inserter(text), format, std::forward<Args>(args)...);
}
}  // namespace

SnapshotWriter::SnapshotWriter(const std::filesystem::path& run_dir)
    : dir_(run_dir / "snapshots"), pvd_(run_dir / "snapshots.pvd") {
    std::filesystem::create_directories(dir_);
}

void SnapshotWriter::write(const World& w) {
    const auto& d = w.disks;
    const auto& b = w.bonds;
    const std::size_t n = d.size(), nb = b.size();
    const Clusters clusters = find_clusters(w);
    std::string x;
    x.reserve(200 * (n + nb) + 2000);
    append(x, "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\">\n<PolyData>\n");
    const Mat2& h = w.cell.h();
    append(x, "<FieldData>\n<DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>\n",
        format_number(w.time));
    append(x, "<DataArray type=\"Float64\" Name=\"cell_h\" NumberOfTuples=\"4\" format=\"ascii\">{} {} {} {}</DataArray>\n",
        format_number(h.xx), format_number(h.xy), format_number(h.yx), format_number(h.yy));
    append(x, "<DataArray type=\"Int32\" Name=\"periodic\" NumberOfTuples=\"2\" format=\"ascii\">{} {}</DataArray>\n",
        w.cell.periodic(0) ? 1 : 0, w.cell.periodic(1) ? 1 : 0);
    append(x, "<DataArray type=\"Int64\" Name=\"step\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>\n</FieldData>\n", w.step);
    append(x, "<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n", n, n, nb);
    append(x, "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for (std::size_t k = 0; k < n; ++k) append(x, "{} {} 0\n", format_number(d.position[k].x), format_number(d.position[k].y));
    append(x, "</DataArray>\n</Points>\n<PointData Scalars=\"radius\">\n");
    append(x, "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n");
    for (std::size_t k = 0; k < n; ++k) append(x, "{}\n", format_number(d.radius[k]));
    append(x, "</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for (std::size_t k = 0; k < n; ++k) {
        const Vec2 v = d.velocity[k] + w.velocity_gradient * d.position[k];
        append(x, "{} {} 0\n", format_number(v.x), format_number(v.y));
    }
    append(x, "</DataArray>\n<DataArray type=\"Float64\" Name=\"omega\" format=\"ascii\">\n");
    for (std::size_t k = 0; k < n; ++k) append(x, "{}\n", format_number(d.omega[k]));
    append(x, "</DataArray>\n<DataArray type=\"Int32\" Name=\"cluster\" format=\"ascii\">\n");
    for (std::size_t k = 0; k < n; ++k) append(x, "{}\n", clusters.id[k]);
    append(x, "</DataArray>\n<DataArray type=\"Int32\" Name=\"id\" format=\"ascii\">\n");
    for (std::size_t k = 0; k < n; ++k) append(x, "{}\n", k);
    append(x, "</DataArray>\n</PointData>\n<CellData Scalars=\"kind\">\n");
    append(x, "<DataArray type=\"Int32\" Name=\"kind\" format=\"ascii\">\n");
    for (std::size_t k = 0; k < n; ++k) append(x, "0\n");
    for (std::size_t k = 0; k < nb; ++k) append(x, "1\n");
    append(x, "</DataArray>\n<DataArray type=\"Float64\" Name=\"beta_over_alpha\" format=\"ascii\">\n");
    for (std::size_t k = 0; k < n; ++k) append(x, "0\n");
    for (std::size_t k = 0; k < nb; ++k) append(x, "{}\n", format_number(b.alpha[k] > 0 ? b.beta[k] / b.alpha[k] : 0.0));
    append(x, "</DataArray>\n<DataArray type=\"Float64\" Name=\"intact_fraction\" format=\"ascii\">\n");
    for (std::size_t k = 0; k < n; ++k) append(x, "1\n");
    for (std::size_t k = 0; k < nb; ++k) append(x, "{}\n", format_number(b.alpha[k] > 0 ? 1.0 - b.beta[k] / b.alpha[k] : 1.0));
    append(x, "</DataArray>\n<DataArray type=\"Float64\" Name=\"fn\" format=\"ascii\">\n");
    for (std::size_t k = 0; k < n; ++k) append(x, "0\n");
    for (std::size_t k = 0; k < nb; ++k) append(x, "{}\n", format_number(b.fn[k]));
    append(x, "</DataArray>\n</CellData>\n");
    append(x, "<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for (std::size_t k = 0; k < n; ++k) append(x, "{}\n", k);
    append(x, "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for (std::size_t k = 0; k < n; ++k) append(x, "{}\n", k + 1);
    append(x, "</DataArray>\n</Verts>\n<Lines>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for (std::size_t k = 0; k < nb; ++k) append(x, "{} {}\n", b.i[k], b.j[k]);
    append(x, "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for (std::size_t k = 0; k < nb; ++k) append(x, "{}\n", 2 * (k + 1));
    append(x, "</DataArray>\n</Lines>\n</Piece>\n</PolyData>\n</VTKFile>\n");

    const std::string name = fmt::format("frame_{:05d}.vtp", times_.size());
    write_file_atomically(dir_ / name, x);
    times_.push_back(w.time);
    files_.push_back("snapshots/" + name);
    std::string pvd = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\">\n<Collection>\n";
    for (std::size_t k = 0; k < times_.size(); ++k)
        pvd += fmt::format("<DataSet timestep=\"{}\" part=\"0\" file=\"{}\"/>\n", format_number(times_[k]), files_[k]);
    pvd += "</Collection>\n</VTKFile>\n";
    write_file_atomically(pvd_, pvd);
}

}  // namespace dembond
