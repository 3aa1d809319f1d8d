// The simulation cell: a parallelogram spanned by the columns of h, periodic along
// none, one or both of its vectors, that deforms with a velocity gradient L (hdot = L h).
//
// The minimum-image rule lives here and only here (architecture rule 5): contacts,
// bonds, neighbour search and measurements all call Cell::minimum_image.
#pragma once

#include <array>
#include <cmath>

#include "dembond/vec2.hpp"

namespace dembond {

class Cell {
public:
    Cell() = default;
    /// A cell with vectors given by the columns of h, its origin at (0, 0).
    Cell(const Mat2& h, bool periodic_x, bool periodic_y) : h_(h), periodic_{periodic_x, periodic_y} {
        refresh();
    }
    static Cell rectangle(double width, double height, bool periodic_x, bool periodic_y) {
        return Cell(Mat2::diagonal(width, height), periodic_x, periodic_y);
    }

    const Mat2& h() const { return h_; }
    const Mat2& h_inverse() const { return h_inv_; }
    bool periodic(int axis) const { return periodic_[axis]; }
    bool any_periodic() const { return periodic_[0] || periodic_[1]; }
    double area() const { return std::abs(h_.det()); }

    /// Fractional coordinates s with x = h s.
    Vec2 fractional(Vec2 x) const { return h_inv_ * x; }
    Vec2 cartesian(Vec2 s) const { return h_ * s; }

    /// The shortest branch vector between two points under the periodicity of the cell:
    /// each periodic fractional component is brought into [-1/2, 1/2). Exact for pairs
    /// closer than half the cell's perpendicular width, which the neighbour search ensures.
    Vec2 minimum_image(Vec2 d) const {
        if (!periodic_[0] && !periodic_[1]) return d;
        Vec2 s = h_inv_ * d;
        if (periodic_[0]) s.x -= std::floor(s.x + 0.5);
        if (periodic_[1]) s.y -= std::floor(s.y + 0.5);
        return h_ * s;
    }

    /// The periodic image of x inside the cell (fractional components in [0, 1)).
    Vec2 wrap(Vec2 x) const {
        if (!periodic_[0] && !periodic_[1]) return x;
        Vec2 s = h_inv_ * x;
        if (periodic_[0]) s.x -= std::floor(s.x);
        if (periodic_[1]) s.y -= std::floor(s.y);
        return h_ * s;
    }

    /// Width of the cell measured perpendicular to the other cell vector (axis 0: across
    /// the second vector's direction). Neighbour cells along a periodic axis must fit in it.
    double perpendicular_width(int axis) const {
        const Vec2 other = axis == 0 ? h_.col1() : h_.col0();
        return area() / norm(other);
    }

    /// Deform the cell by one step of the velocity gradient: h <- (I + L dt) h.
    void deform(const Mat2& velocity_gradient, double dt) {
        h_ = (Mat2::identity() + velocity_gradient * dt) * h_;
        refresh();
    }
    void set_h(const Mat2& h) { h_ = h; refresh(); }

private:
    void refresh() { h_inv_ = h_.inverse(); }

    Mat2 h_ = Mat2::identity();
    Mat2 h_inv_ = Mat2::identity();
    std::array<bool, 2> periodic_{false, false};
};

}  // namespace dembond
