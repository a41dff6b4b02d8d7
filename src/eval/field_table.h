// The ocean current of a scenario sampled on a square lattice, as `auvtrack field` writes it.
#pragma once

#include <ostream>

#include "config/scenario.h"

namespace auvtrack {

// Grid points per side of a field table: 4001² rows (about 1.3 GB of CSV) is the most a
// table may ask for; a larger grid is a typing error, not a request worth a full disk.
inline constexpr int kMinFieldGrid = 2;
inline constexpr int kMaxFieldGrid = 4001;

// Writes "x,y,u,v,speed,vorticity" and grid × grid rows (edges of the arena included, rows
// of constant y from −h to h) of the current at time_s. Throws std::invalid_argument naming
// the value for a grid outside [kMinFieldGrid, kMaxFieldGrid] or a time that is not finite
// and >= 0.
void write_field_csv(std::ostream& out, const Scenario& scenario, double time_s, int grid);

}  // namespace auvtrack
