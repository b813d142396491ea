#pragma once
// The contact sheet of `gripkit objects render`: every object of a set drawn on the table in one PNG, flat
// shaded from the front right, one tile each at one common scale, labelled with id, size and mass.

#include <string>
#include <vector>

#include "sim/plant/surface_mesh.hpp"

namespace gk::tools {

struct SheetObject {
  std::string label;         // first line: the id
  std::string caption;       // second line: size and mass
  sim::SurfaceMesh surface;  // object frame, z up, origin on the table
};

struct SheetOptions {
  int columns = 4;
  int tile_px = 260;
};

// Writes the PNG; throws std::runtime_error with one line if it cannot.
void write_contact_sheet(const std::vector<SheetObject>& objects, const SheetOptions& options,
                         const std::string& png_path);

}  // namespace gk::tools
