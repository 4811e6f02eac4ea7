#pragma once
/// \file hybrid.hpp
/// Umbrella header of the Stride hybrid core.

#include "stride/hybrid/flow.hpp"
#include "stride/hybrid/guard.hpp"
#include "stride/hybrid/hybrid_system.hpp"
#include "stride/hybrid/port_hamiltonian.hpp"
#include "stride/hybrid/simulator.hpp"
#include "stride/hybrid/trajectory.hpp"
#include "stride/hybrid/types.hpp"
