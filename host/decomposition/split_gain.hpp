#pragma once
// The split acceptance measure of fit-and-split, shared by the builder and BoxTree::leaves_at() so that
// both evaluate it with identical arithmetic.
//   Theta* = (V(C1) + V(C2) + V(rest)) / (V(P) + V(rest))
// V(rest) is the volume of the other current leaves (the frontier of the breadth-first build minus P).
// A degenerate denominator (zero volume everywhere) yields 1 (no gain).

namespace gk::host {

inline double split_gain(double parent_volume, double children_volume, double rest_volume) {
  const double den = parent_volume + rest_volume;
  if (!(den > 0.0)) return 1.0;
  return (children_volume + rest_volume) / den;
}

}  // namespace gk::host
