#pragma once
// Umbrella header of tfsi_interp: lattice, pMesh, CFD <-> pMesh weights (F, B), particles (F', B').
#include "tfsi/interp/lattice.hpp"
#include "tfsi/interp/particles.hpp"
#include "tfsi/interp/pmesh.hpp"
#include "tfsi/interp/weights.hpp"
