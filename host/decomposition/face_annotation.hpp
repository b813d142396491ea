#pragma once
// Face annotation of a box tree's leaves: occlusion (another leaf box covers the face), blocked edges
// (the neighbouring face across an edge is occluded) and the 2.5D projection image of each leaf face.
// Not real-time.

#include <string>

#include "host/decomposition/box_tree.hpp"

namespace gk::host {

struct FaceAnnotationOptions {
  // A face is occluded when at least `occlusion_fraction` of a 7x7 grid of its points, pushed
  // `contact_tolerance` outwards, lies inside another leaf box grown by `contact_tolerance`.
  double contact_tolerance = 0.004;  // m
  double occlusion_fraction = 0.5;
  bool projections = true;    // compute the projection images of leaf faces
  double pixel_size = 0.001;  // m per pixel of the full-resolution image
  int max_image_size = 256;   // cap on pixels per side (pixel_size grows to respect it)
};

// Recomputes occluded / blocked_edges of every face of every box (non-leaf faces are cleared) and the
// projection images of the leaf faces (non-leaf images are cleared).
void annotate_faces(BoxTree& tree, const FaceAnnotationOptions& options = {});

// Projection of a box's points onto face `face` (0..5); see ProjectionImage for the convention.
ProjectionImage project_onto_face(const BoxTree& tree, const Box& box, int face,
                                  const FaceAnnotationOptions& options = {});

// Writes every non-empty leaf-face projection as an 8-bit binary PGM (P5) into `directory`
// ("box<id>_face<f>.pgm"; grey 0 = no point, 255 = at the face, 1 = at the far side) and stores the
// path in ProjectionImage::pgm_path. Creates the directory. Throws std::runtime_error naming the file
// on failure.
void write_projection_pgms(BoxTree& tree, const std::string& directory);

// Writes one image as PGM (same encoding).
void write_pgm(const ProjectionImage& image, const std::string& path);

}  // namespace gk::host
