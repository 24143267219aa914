// The discretised pipe: nodes, elements with precomputed quadrature data,
// lumped mass, end faces and the outer-surface interface handed to the
// coupler. Built once by build_pipe_model() (the only place that sees
// deal.II); everything the explicit loop needs is plain arrays.
//
// Conventions:
// - The pipe axis is the x axis; the trailing end is x = 0, the leading
//   (pulled) end is x = length. The pull is in +x.
// - Around the circumference the angle theta runs from +y towards +z:
//   springline (+y) theta = 0, crown (+z, top) 90 deg, the other springline
//   (-y) 180 deg, invert (-z, bottom) 270 deg. z is vertical, up.
// - Node n owns degrees of freedom 3n, 3n+1, 3n+2 (x, y, z).
// - Nodes are placed on the true circles; with degree 1 the elements are
//   straight-sided, so the cross-section is a polygon (see cross_section_area).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace fdcosim::fe {

struct PipeGeometry {
  double outside_diameter = 0.1143;  // m, paper section 3.1
  double wall_thickness = 0.0103;    // m
  double length = 3.85;              // m
  unsigned elements_around = 16;     // 16 x 77 x 1 = 1232 hex8 of 5 cm x 2.25 cm
  unsigned elements_along = 77;
  unsigned elements_through = 1;
  unsigned degree = 1;  // 1: eight-node hexahedra (paper); 2: 27-node
  // Add the nine internal bending modes of Wilson and Taylor
  // (incompatible_modes.hpp), which lift the eight-node element's shear
  // locking in ring bending. Unset: on for degree 1, off for degree 2 (the
  // 27-node element does not lock); true with degree 2 is refused.
  std::optional<bool> incompatible_modes;
  bool uses_incompatible_modes() const { return incompatible_modes.value_or(degree == 1); }
  // Where the axis lies in the frame of a coupled scene (the DEM box), m.
  // The FE model itself keeps its axis at y = z = 0; only what is exchanged
  // with the coupler (interface coordinates and positions) is shifted.
  double axis_y = 0.0;
  double axis_z = 0.0;
};

/// Outer-surface mesh handed to the coupler: a structured lattice of
/// n_around x n_along_nodes nodes; interface node m = i * n_around + j
/// (i along x from the trailing end, j around from theta = 0). For degree 2
/// each element face is split into four quads through its nine nodes.
struct InterfaceMesh {
  std::size_t n_around = 0;       // lattice nodes around the circumference
  std::size_t n_along_nodes = 0;  // lattice nodes along the pipe
  std::vector<std::uint32_t> nodes;  // interface node m -> pipe node id
  /// Four interface-node indices per quad, counter-clockwise seen from
  /// outside (right-hand normal points out of the pipe).
  std::vector<std::array<std::uint32_t, 4>> quads;

  std::uint32_t lattice_node(std::size_t i_along, std::size_t j_around) const {
    return nodes[i_along * n_around + (j_around % n_around)];
  }
};

struct PipeModel {
  PipeGeometry geometry;
  double density = 0.0;  // kg/m^3

  std::size_t n_nodes = 0;
  std::vector<double> reference_positions;  // 3 per node

  // Elements: nodes and, per quadrature point, the reference-configuration
  // shape-function gradients dN_a/dX (3 per node) and the weight JxW.
  std::size_t n_elements = 0;
  unsigned nodes_per_element = 0;
  unsigned quadrature_points_per_element = 0;
  std::vector<std::uint32_t> element_nodes;  // n_elements * nodes_per_element
  std::vector<double> shape_gradients;       // [element][q][node][3]
  std::vector<double> jxw;                   // [element][q]
  /// With incompatible modes: G_kJ of the three bubble modes k at each
  /// quadrature point (incompatible_modes.hpp); empty otherwise.
  std::vector<double> enhanced_gradients;  // [element][q][mode][3]
  /// The 8 corner nodes of each element in VTK/XDMF hexahedron order.
  std::vector<std::uint32_t> element_corners;

  /// Row-sum lumped mass per node (the same for its three components).
  std::vector<double> lumped_mass;

  /// Integral of each node's shape function over the outer surface, m^2:
  /// a uniform traction t gives the consistent nodal force t * weight.
  std::vector<double> outer_surface_weights;
  /// The same over the leading-end face (x = length).
  std::vector<double> leading_face_weights;

  std::vector<std::uint32_t> leading_end_nodes;   // x = length
  std::vector<std::uint32_t> trailing_end_nodes;  // x = 0

  InterfaceMesh interface;

  /// Area of the discretised cross-section (polygonal for degree 1), m^2.
  double cross_section_area = 0.0;
  /// Outer perimeter of the discretised cross-section, m.
  double outer_perimeter = 0.0;

  std::size_t n_dofs() const { return 3 * n_nodes; }
  double total_mass() const;
};

/// Builds the pipe with deal.II (Triangulation, FE_Q, DoFHandler, FEValues).
PipeModel build_pipe_model(const PipeGeometry& geometry, double density);

/// Index j of the lattice line nearest to angle `theta_degrees`.
std::size_t nearest_line_around(const InterfaceMesh& interface, double theta_degrees);

}  // namespace fdcosim::fe
