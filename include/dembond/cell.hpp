// The simulation cell: a parallelogram spanned by the columns of h, periodic along
// none, one or both of its vectors, that deforms with a velocity gradient L (hdot = L h).
//
// The minimum-image rule lives here and only here (docs/design.md, principle 5): contacts,
// bonds, neighbour search and measurements all call Cell::minimum_image.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>

#include "dembond/vec2.hpp"

namespace dembond {

/// The case of a cell, for loops that want it decided once (Cell::minimum_image_as).
enum class CellKind : unsigned char {
    open,          ///< no periodic axis: the minimum image is the difference itself
    periodic_box,  ///< a rectangle periodic along both axes
    general,       ///< anything else (sheared, or periodic along one axis)
};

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
    CellKind kind() const { return kind_; }
    double area() const { return std::abs(h_.det()); }

    /// Fractional coordinates s with x = h s.
    Vec2 fractional(Vec2 x) const {
        if (rectangular_) {
            const Vec2 s{h_inv_.xx * x.x, h_inv_.yy * x.y};
            if (!has_zero(s)) return s;  // see exact_if_nonzero below
        }
        return h_inv_ * x;
    }
    Vec2 cartesian(Vec2 s) const {
        if (rectangular_) {
            const Vec2 x{h_.xx * s.x, h_.yy * s.y};
            if (!has_zero(x)) return x;
        }
        return h_ * s;
    }

    /// The shortest branch vector between two points under the periodicity of the cell:
    /// each periodic fractional component is brought into [-1/2, 1/2). Exact for pairs
    /// closer than half the cell's perpendicular width, which the neighbour search ensures.
    // always inlined: the contact and bond loops call it per item (it is small once the kind is known)
    [[gnu::always_inline]] Vec2 minimum_image(Vec2 d) const {
        switch (kind_) {
            case CellKind::open: return minimum_image_as<CellKind::open>(d);
            case CellKind::periodic_box: return minimum_image_as<CellKind::periodic_box>(d);
            // [[unlikely]]: a sheared cell's image stays out of line where the kind is not known at
            // compile time, so that callers' hot paths keep their size whatever the compiler's
            // inlining budget (inlined, it made the scalar bond loop 8 % slower)
            default: [[unlikely]] return general_image(d);
        }
    }
    /// minimum_image for a cell known to be of kind K (the same bits).
    template <CellKind K>
    Vec2 minimum_image_as(Vec2 d) const {
        if constexpr (K == CellKind::open) {
            return d;
        } else if constexpr (K == CellKind::periodic_box) {
            Vec2 s{h_inv_.xx * d.x, h_inv_.yy * d.y};
            s.x -= std::floor(s.x + 0.5);
            s.y -= std::floor(s.y + 0.5);
            const Vec2 r{h_.xx * s.x, h_.yy * s.y};
            if (!has_zero(r)) [[likely]] return r;  // see exact_if_nonzero below
            return full_image(d);
        } else {
            return minimum_image(d);
        }
    }

    /// The periodic image of x inside the cell (fractional components in [0, 1)).
    Vec2 wrap(Vec2 x) const { return kind_ == CellKind::periodic_box ? wrap_as<CellKind::periodic_box>(x) : general_wrap(x); }
    template <CellKind K>
    Vec2 wrap_as(Vec2 x) const {
        if constexpr (K == CellKind::open) {
            return x;
        } else if constexpr (K == CellKind::periodic_box) {
            Vec2 s{h_inv_.xx * x.x, h_inv_.yy * x.y};
            s.x -= std::floor(s.x);
            s.y -= std::floor(s.y);
            const Vec2 r{h_.xx * s.x, h_.yy * s.y};
            if (!has_zero(r)) [[likely]] return r;
            return full_wrap(x);
        } else {
            return wrap(x);
        }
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
    /// Whether a component is a zero of either sign (the short forms' fallback test, on the bits).
    static bool has_zero(Vec2 v) {
        return std::min(std::bit_cast<std::uint64_t>(v.x) << 1, std::bit_cast<std::uint64_t>(v.y) << 1) == 0;
    }
    // exact_if_nonzero: in a rectangular cell (h diagonal, so its inverse is too) the products
    // with the zero off-diagonal terms add a signed zero, which changes nothing but the sign of
    // a zero. The short forms above therefore give the general forms' bits whenever every
    // component of the result is nonzero, and fall back to them otherwise (the contact loop
    // spends a good part of its time here; tests/unit/engine/test_cell_fast.cpp checks it).
    void refresh() {
        h_inv_ = h_.inverse();
        rectangular_ = h_.xy == 0.0 && h_.yx == 0.0;
        kind_ = !periodic_[0] && !periodic_[1] ? CellKind::open
                : rectangular_ && periodic_[0] && periodic_[1] ? CellKind::periodic_box
                                                               : CellKind::general;
    }
    Vec2 general_image(Vec2 d) const {
        if (!periodic_[0] && !periodic_[1]) return d;
        if (rectangular_) {
            Vec2 s{h_inv_.xx * d.x, h_inv_.yy * d.y};
            if (periodic_[0]) s.x -= std::floor(s.x + 0.5);
            if (periodic_[1]) s.y -= std::floor(s.y + 0.5);
            const Vec2 r{h_.xx * s.x, h_.yy * s.y};
            if (!has_zero(r)) return r;
        }
        return full_image(d);
    }
    Vec2 full_image(Vec2 d) const {
        Vec2 s = h_inv_ * d;
        if (periodic_[0]) s.x -= std::floor(s.x + 0.5);
        if (periodic_[1]) s.y -= std::floor(s.y + 0.5);
        return h_ * s;
    }

    Vec2 general_wrap(Vec2 x) const {
        if (!periodic_[0] && !periodic_[1]) return x;
        if (rectangular_) {
            Vec2 s{h_inv_.xx * x.x, h_inv_.yy * x.y};
            if (periodic_[0]) s.x -= std::floor(s.x);
            if (periodic_[1]) s.y -= std::floor(s.y);
            const Vec2 r{h_.xx * s.x, h_.yy * s.y};
            if (!has_zero(r)) return r;
        }
        return full_wrap(x);
    }
    Vec2 full_wrap(Vec2 x) const {
        Vec2 s = h_inv_ * x;
        if (periodic_[0]) s.x -= std::floor(s.x);
        if (periodic_[1]) s.y -= std::floor(s.y);
        return h_ * s;
    }


    Mat2 h_ = Mat2::identity();
    Mat2 h_inv_ = Mat2::identity();
    std::array<bool, 2> periodic_{false, false};
    bool rectangular_ = true;
    CellKind kind_ = CellKind::open;
};

}  // namespace dembond
