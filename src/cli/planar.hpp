// `soilpen simulate --model planar`: the planar 3-DOF model (soilpen/planar.hpp).
#pragma once

#include <ostream>

#include "simulate.hpp"

namespace soilpen::cli {

/// Solves the planar model per velocity and prints depth, path, pitch, broach flag, stop
/// reason and energy balance (text or JSON); --history writes the planar history CSV. The
/// detonator cap is not modelled (the rigid nose alone). `args` is validated as for the 1-D
/// model; a stop velocity of 0 is rejected (the planar stop is on the centre of mass speed).
void run_simulate_planar(const SimulateArgs& args, std::ostream& out);

}  // namespace soilpen::cli
