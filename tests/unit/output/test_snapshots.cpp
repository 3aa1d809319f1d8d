// The snapshot datasets of SnapshotWriter (docs/output-format.md), written as ASCII and read
// back as text: a bond and a contact across a periodic boundary drawn as two halves ending at
// the pair's midpoint images, the contact network's spring forces against the linear law by
// hand, and the displacement of a disk followed across the boundary. (The binary encoding is
// checked against the ASCII one by ParaView's reader and by tests/data/check_vtk.py.)
#include <gtest/gtest.h>

#include <sstream>

#include "dembond/output.hpp"
#include "support/builders.hpp"

namespace dembond {
namespace {

namespace fs = std::filesystem;

/// The values of the DataArray called `name` (or of the first unnamed one, the points, for
/// name "") in `section` of an ASCII snapshot file.
std::vector<double> ascii_array(const fs::path& file, const std::string& section, const std::string& name) {
    const std::string text = testing::read_text(file);
    std::size_t at = text.find("<" + section + ">");
    EXPECT_NE(at, std::string::npos) << file << " has no " << section;
    if (at == std::string::npos) return {};
    at = text.find(name.empty() ? "<DataArray" : "Name=\"" + name + "\"", at);
    EXPECT_LT(at, text.find("</" + section + ">", text.find("<" + section + ">"))) << section << " has no " << name;
    const std::size_t begin = text.find('>', at) + 1, end = text.find("</DataArray>", begin);
    std::istringstream in(text.substr(begin, end - begin));
    std::vector<double> v;
    for (double x; in >> x;) v.push_back(x);
    return v;
}

class Snapshots : public ::testing::Test {
protected:
    // a 10 m periodic square; disk 0 at x = 0.5, disk 1 at x = 9.7 (its image at -0.3): they
    // overlap by 0.2 across the boundary x = 0
    void SetUp() override {
        dir_ = testing::fresh_dir("snapshots_unit");
        w_ = testing::make_world(Cell::rectangle(10.0, 10.0, true, true), kKn);
        testing::add_disk(w_, {0.5, 5.0}, 0.5, {1.0, 2.0});
        testing::add_disk(w_, {9.7, 5.0}, 0.5);
        testing::add_disk(w_, {5.0, 2.0}, 0.5);
        testing::add_linear_bond(w_, 0, 1, 5e7, 2e7, 0.0);
        w_.pairs.i = {0};
        w_.pairs.j = {1};
        w_.pairs.shear_force = {3.0};
    }
    static constexpr double kKn = 1e8;
    fs::path dir_;
    World w_;
};

TEST_F(Snapshots, PairsAcrossThePeriodicBoundaryAreTwoHalves) {
    SnapshotWriter writer(dir_, VtkFormat::ascii);
    writer.write(w_);
    // the three centres, then x0 + d/2 and x1 - d/2 with d = (-0.8, 0) the minimum image from 0 to 1
    const std::vector<double> centres{0.5, 5, 0, 9.7, 5, 0, 5, 2, 0}, halves{0.1, 5, 0, 10.1, 5, 0};
    auto expect_points = [](const std::vector<double>& got, const std::vector<std::vector<double>>& parts) {
        std::vector<double> expected;
        for (const auto& p : parts) expected.insert(expected.end(), p.begin(), p.end());
        ASSERT_EQ(got.size(), expected.size());
        for (std::size_t k = 0; k < expected.size(); ++k) EXPECT_NEAR(got[k], expected[k], 1e-12) << k;
    };
    // the bond: line 0 -> its half end at x = 0.1, the other half end at x = 10.1 -> 1
    const fs::path bonds = dir_ / "snapshots/bonds_00000.vtp";
    expect_points(ascii_array(bonds, "Points", ""), {centres, halves});
    EXPECT_EQ(ascii_array(bonds, "Lines", "connectivity"), (std::vector<double>{0, 3, 4, 1}));
    EXPECT_EQ(ascii_array(bonds, "Lines", "offsets"), (std::vector<double>{2, 4}));
    // the network: the bond, then the touching pair, each by halves
    const fs::path network = dir_ / "snapshots/contacts_00000.vtp";
    expect_points(ascii_array(network, "Points", ""), {centres, halves, halves});
    EXPECT_EQ(ascii_array(network, "Lines", "connectivity"), (std::vector<double>{0, 3, 4, 1, 0, 5, 6, 1}));
    EXPECT_EQ(ascii_array(bonds, "CellData", "bond"), (std::vector<double>{0, 0}));
    EXPECT_EQ(ascii_array(bonds, "CellData", "i"), (std::vector<double>{0, 0}));
    EXPECT_EQ(ascii_array(bonds, "CellData", "j"), (std::vector<double>{1, 1}));
}

TEST_F(Snapshots, TheNetworkHoldsTheBondAndTheContactWithTheirForces) {
    w_.bonds.fn = {-7.0};  // a bond in compression, tension positive
    w_.bonds.fs = {2.5};
    SnapshotWriter writer(dir_, VtkFormat::ascii);
    writer.write(w_);
    const fs::path file = dir_ / "snapshots/contacts_00000.vtp";
    // two lines per pair (halves): the bond's, then the contact's
    EXPECT_EQ(ascii_array(file, "CellData", "bonded"), (std::vector<double>{1, 1, 0, 0}));
    const double fn = -kKn * 0.2;  // the linear law's spring kn * overlap, a compression
    const std::vector<double> got_fn = ascii_array(file, "CellData", "fn"), got_fs = ascii_array(file, "CellData", "fs");
    const std::vector<double> got_magnitude = ascii_array(file, "CellData", "magnitude");
    ASSERT_EQ(got_fn.size(), 4u);
    EXPECT_EQ(got_fn[0], -7.0);
    EXPECT_EQ(got_fs[0], 2.5);
    EXPECT_NEAR(got_magnitude[0], std::hypot(7.0, 2.5), 1e-8);
    EXPECT_NEAR(got_fn[2], fn, 1e-9 * kKn);
    EXPECT_EQ(got_fs[2], 3.0);  // the shear spring's history, below the Coulomb limit 0.5 |fn|
    EXPECT_NEAR(got_magnitude[3], std::hypot(fn, 3.0), 1e-9 * kKn);
}

TEST_F(Snapshots, DisplacementFollowsADiskAcrossTheBoundary) {
    w_.velocity_gradient = Mat2{0.1, 0.0, 0.0, 0.0};
    SnapshotWriter writer(dir_, VtkFormat::ascii);
    writer.write(w_);
    // disk 0 moves 30 steps of -0.1 in x: from 0.5 through the boundary to 7.5 (wrapped)
    for (int step = 0; step < 30; ++step) {
        Vec2& x = w_.disks.position[0];
        x.x -= 0.1;
        if (x.x < 0.0) x.x += 10.0;
        writer.follow(w_);
    }
    writer.write(w_);
    const fs::path frame = dir_ / "snapshots/frame_00001.vtp";
    const std::vector<double> moved = ascii_array(frame, "PointData", "displacement");
    ASSERT_EQ(moved.size(), 9u);
    EXPECT_NEAR(moved[0], -3.0, 1e-9);
    EXPECT_EQ(moved[1], 0.0);
    EXPECT_EQ(moved[3], 0.0);
    // velocity adds the mean field L x to the stored fluctuation: 1 + 0.1 * 7.5
    const std::vector<double> v = ascii_array(frame, "PointData", "velocity");
    const std::vector<double> dv = ascii_array(frame, "PointData", "velocity_fluctuation");
    EXPECT_NEAR(v[0], 1.0 + 0.1 * w_.disks.position[0].x, 1e-12);
    EXPECT_EQ(dv[0], 1.0);
    EXPECT_EQ(dv[1], 2.0);
    EXPECT_NEAR(v[3], 0.1 * 9.7, 1e-12);
    EXPECT_EQ(dv[3], 0.0);
    // the outline: the cell's four corners, closed
    const fs::path cell = dir_ / "snapshots/cell_00001.vtp";
    EXPECT_EQ(ascii_array(cell, "Points", ""), (std::vector<double>{0, 0, 0, 10, 0, 0, 10, 10, 0, 0, 10, 0}));
    EXPECT_EQ(ascii_array(cell, "Lines", "connectivity"), (std::vector<double>{0, 1, 2, 3, 0}));
}

TEST(VtkFormat, NamesAreParsed) {
    EXPECT_EQ(parse_vtk_format("binary"), VtkFormat::binary);
    EXPECT_EQ(parse_vtk_format("ascii"), VtkFormat::ascii);
    EXPECT_THROW(parse_vtk_format("xml"), std::invalid_argument);
}

}  // namespace
}  // namespace dembond
