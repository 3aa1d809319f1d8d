#include "dembond/world.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace dembond {

void DiskArrays::resize(std::size_t n) {
    position.resize(n);
    velocity.resize(n);
    omega.resize(n, 0.0);
    theta.resize(n, 0.0);
    force.resize(n);
    moment.resize(n, 0.0);
    radius.resize(n, 0.0);
    inv_mass.resize(n, 0.0);
    inv_inertia.resize(n, 0.0);
    groups.resize(n, 0u);
}

void BondArrays::resize(std::size_t n) {
    for_each_array([n](auto& v, auto fill) { v.resize(n, fill); });
}

void BondArrays::reserve(std::size_t n) {
    for_each_array([n](auto& v, auto) { v.reserve(n); });
}

namespace {
// Keeps the items of v whose flag is clear, in order; the items before `first` (the first
// flagged one) stay where they are.
template <class T>
void compact(std::vector<T>& v, const std::vector<std::uint8_t>& flag, std::size_t first) {
    std::size_t out = std::min(first, v.size());
    for (std::size_t k = out; k < v.size(); ++k)
        if (!flag[k]) v[out++] = v[k];
    v.resize(out);
}
}  // namespace

void BondArrays::erase_flagged(const std::vector<std::uint8_t>& flag) {
    // a break is a few bonds among many, at random places: the arrays move only from the first
    const std::size_t first = static_cast<std::size_t>(std::find_if(flag.begin(), flag.end(), [](std::uint8_t f) { return f != 0; }) - flag.begin());
    if (first >= size()) return;
    for_each_array([&flag, first](auto& v, auto) { compact(v, flag, first); });
}

std::size_t World::add_disk(Vec2 p, double r, double density) {
    if (!(r > 0.0)) throw std::invalid_argument("disk radius must be > 0 m");
    const std::size_t k = disks.size();
    disks.resize(k + 1);
    disks.position[k] = p;
    disks.radius[k] = r;
    const double mass = density * std::numbers::pi * r * r;  // per unit thickness
    disks.inv_mass[k] = 1.0 / mass;
    disks.inv_inertia[k] = 1.0 / (0.5 * mass * r * r);
    return k;
}

int World::group_index(const std::string& name) const {
    for (std::size_t g = 0; g < group_names.size(); ++g)
        if (group_names[g] == name) return static_cast<int>(g);
    return -1;
}

int World::add_group(const std::string& name) {
    if (const int g = group_index(name); g >= 0) return g;
    if (group_names.size() >= 32) throw std::invalid_argument("at most 32 groups");
    group_names.push_back(name);
    return static_cast<int>(group_names.size() - 1);
}

}  // namespace dembond
