// The plain serial reference loops behind the step's seam (step_path.hpp).
#pragma once

#include "engine/step_path.hpp"

namespace dembond {

class ReferencePath final : public StepPath {
public:
    void integrate(World& world, const Controls& controls, const std::vector<std::uint8_t>& prescribed,
                   NeighborList& neighbors) override;
    ForceSums forces(World& world, const Controls& controls, const ForcePass& pass, std::vector<std::uint8_t>& broken,
                     std::int64_t list_version) override;

private:
    static void contact_forces(World& world, const Controls& controls, const ForcePass& pass, ForceSums& out);
    static void bond_forces(World& world, const Controls& controls, const ForcePass& pass,
                            std::vector<std::uint8_t>& broken, ForceSums& out);
};

}  // namespace dembond
