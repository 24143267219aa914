// Builds the discretised pipe with deal.II: a structured hexahedral mesh of
// the tube (radial x around x along), FE_Q of degree 1 or 2 for each of the
// three displacement components, and the element data the explicit loop
// reuses every step (shape gradients, JxW, lumped mass, surface weights).
// This is the only translation unit of the library that includes deal.II.
#include <fdcosim/fe/pipe_model.hpp>

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_renumbering.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/grid/manifold_lib.h>
#include <deal.II/grid/tria.h>

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace fdcosim::fe {
namespace {

using dealii::Point;

constexpr double pi = 3.14159265358979323846;

void check_geometry(const PipeGeometry& g) {
  if (!(g.outside_diameter > 0.0) || !(g.wall_thickness > 0.0) || !(g.length > 0.0))
    throw std::invalid_argument("pipe geometry: diameter, wall thickness and length must be > 0");
  if (!(2.0 * g.wall_thickness < g.outside_diameter))
    throw std::invalid_argument("pipe geometry: the wall thickness must be less than the radius");
  if (g.elements_around < 3 || g.elements_along < 1 || g.elements_through < 1)
    throw std::invalid_argument("pipe geometry: need >= 3 elements around and >= 1 along and through");
  if (g.degree != 1 && g.degree != 2)
    throw std::invalid_argument("pipe geometry: element degree must be 1 or 2");
  if (g.incompatible_modes.value_or(false) && g.degree != 1)
    throw std::invalid_argument("pipe geometry: incompatible modes are for degree 1 (eight-node) elements");
}

// Vertices on the true circles; cell axes (radial, around, along) form a
// right-handed frame, so every Jacobian is positive.
void make_tube(const PipeGeometry& g, dealii::Triangulation<3>& tria) {
  const unsigned n_r = g.elements_through + 1, n_t = g.elements_around, n_x = g.elements_along + 1;
  const double outer = 0.5 * g.outside_diameter, inner = outer - g.wall_thickness;
  std::vector<Point<3>> vertices;
  vertices.reserve(std::size_t(n_r) * n_t * n_x);
  for (unsigned i = 0; i < n_x; ++i)
    for (unsigned j = 0; j < n_t; ++j)
      for (unsigned k = 0; k < n_r; ++k) {
        const double radius = inner + (outer - inner) * k / g.elements_through;
        const double theta = 2.0 * pi * j / n_t;
        vertices.emplace_back(g.length * i / g.elements_along, radius * std::cos(theta),
                              radius * std::sin(theta));
      }
  auto vertex = [&](unsigned i, unsigned j, unsigned k) { return (i * n_t + (j % n_t)) * n_r + k; };
  std::vector<dealii::CellData<3>> cells;
  for (unsigned i = 0; i + 1 < n_x; ++i)
    for (unsigned j = 0; j < n_t; ++j)
      for (unsigned k = 0; k + 1 < n_r; ++k) {
        dealii::CellData<3> cell;
        for (unsigned c = 0; c < 8; ++c)  // deal.II vertex c = (a, b, d) bits: radial, around, along
          cell.vertices[c] = vertex(i + ((c >> 2) & 1), j + ((c >> 1) & 1), k + (c & 1));
        cells.push_back(cell);
      }
  tria.create_triangulation(vertices, cells, dealii::SubCellData());
  tria.set_all_manifold_ids(0);
  tria.set_manifold(0, dealii::CylindricalManifold<3>(dealii::Tensor<1, 3>({1.0, 0.0, 0.0}),
                                                      Point<3>(0.0, 0.0, 0.0)));
}

enum class FaceKind { inner, outer, trailing, leading };

// End faces by their centre's x; side faces by the radius of a vertex
// (vertices lie on the circles, a facet's centre does not).
FaceKind classify_face(const Point<3>& centre, const Point<3>& vertex, const PipeGeometry& g) {
  const double tolerance = 1e-9 * g.length;
  if (std::abs(centre[0]) < tolerance) return FaceKind::trailing;
  if (std::abs(centre[0] - g.length) < tolerance) return FaceKind::leading;
  const double mid_wall = 0.5 * g.outside_diameter - 0.5 * g.wall_thickness;
  return std::hypot(vertex[1], vertex[2]) > mid_wall ? FaceKind::outer : FaceKind::inner;
}

void build_interface(PipeModel& model, const std::vector<char>& on_outer) {
  const PipeGeometry& g = model.geometry;
  InterfaceMesh& mesh = model.interface;
  mesh.n_around = std::size_t(g.degree) * g.elements_around;
  mesh.n_along_nodes = std::size_t(g.degree) * g.elements_along + 1;
  const std::uint32_t unset = std::uint32_t(-1);
  mesh.nodes.assign(mesh.n_around * mesh.n_along_nodes, unset);
  for (std::size_t n = 0; n < model.n_nodes; ++n) {
    if (!on_outer[n]) continue;
    const double* p = &model.reference_positions[3 * n];
    double theta = std::atan2(p[2], p[1]);
    if (theta < 0.0) theta += 2.0 * pi;
    const auto j = std::size_t(std::lround(theta / (2.0 * pi) * mesh.n_around)) % mesh.n_around;
    const auto i = std::size_t(std::lround(p[0] / g.length * (mesh.n_along_nodes - 1)));
    std::uint32_t& slot = mesh.nodes[i * mesh.n_around + j];
    if (slot != unset) throw std::logic_error("pipe mesh: two outer nodes share one lattice point");
    slot = std::uint32_t(n);
  }
  for (std::uint32_t id : mesh.nodes)
    if (id == unset) throw std::logic_error("pipe mesh: outer-surface lattice is incomplete");
  // Quad (i, j): (i,j) -> (i,j+1) -> (i+1,j+1) -> (i+1,j); e_theta x e_x = e_r.
  for (std::size_t i = 0; i + 1 < mesh.n_along_nodes; ++i)
    for (std::size_t j = 0; j < mesh.n_around; ++j) {
      const std::size_t jn = (j + 1) % mesh.n_around;
      mesh.quads.push_back({std::uint32_t(i * mesh.n_around + j), std::uint32_t(i * mesh.n_around + jn),
                            std::uint32_t((i + 1) * mesh.n_around + jn),
                            std::uint32_t((i + 1) * mesh.n_around + j)});
    }
}

}  // namespace

double PipeModel::total_mass() const {
  return std::accumulate(lumped_mass.begin(), lumped_mass.end(), 0.0);
}

std::size_t nearest_line_around(const InterfaceMesh& interface, double theta_degrees) {
  const double turns = theta_degrees / 360.0 - std::floor(theta_degrees / 360.0);
  return std::size_t(std::lround(turns * interface.n_around)) % interface.n_around;
}

PipeModel build_pipe_model(const PipeGeometry& geometry, double density) {
  check_geometry(geometry);
  if (!(density > 0.0)) throw std::invalid_argument("pipe density must be > 0");
  PipeModel model;
  model.geometry = geometry;
  model.density = density;

  dealii::Triangulation<3> tria;
  make_tube(geometry, tria);
  const unsigned degree = geometry.degree;
  const dealii::FE_Q<3> scalar_fe(degree);
  const dealii::FESystem<3> fe(scalar_fe, 3);
  const dealii::MappingQ<3> mapping(degree);
  dealii::DoFHandler<3> dof_handler(tria);
  dof_handler.distribute_dofs(fe);
  // All three components of a node consecutive: dof = 3 * node + component.
  dealii::DoFRenumbering::support_point_wise(dof_handler);

  model.n_nodes = dof_handler.n_dofs() / 3;
  std::vector<Point<3>> support_points(dof_handler.n_dofs());
  dealii::DoFTools::map_dofs_to_support_points(mapping, dof_handler, support_points);
  model.reference_positions.resize(3 * model.n_nodes);
  for (std::size_t n = 0; n < model.n_nodes; ++n)
    for (unsigned c = 0; c < 3; ++c) model.reference_positions[3 * n + c] = support_points[3 * n][c];

  const dealii::QGauss<3> quadrature(degree + 1);
  const dealii::QGauss<2> face_quadrature(degree + 1);
  dealii::FEValues<3> values(mapping, scalar_fe, quadrature,
                             dealii::update_values | dealii::update_gradients | dealii::update_JxW_values);
  dealii::FEFaceValues<3> face_values(mapping, scalar_fe, face_quadrature,
                                      dealii::update_values | dealii::update_JxW_values |
                                          dealii::update_quadrature_points);

  // Incompatible modes need the Jacobian at the element centre (Taylor's
  // constant-Jacobian form, incompatible_modes.hpp).
  const dealii::QMidpoint<3> centre_quadrature;
  dealii::FEValues<3> centre_values(mapping, scalar_fe, centre_quadrature,
                                    dealii::update_inverse_jacobians | dealii::update_JxW_values);
  const bool enhanced = geometry.uses_incompatible_modes();

  const unsigned npe = scalar_fe.n_dofs_per_cell(), nq = quadrature.size();
  model.n_elements = tria.n_active_cells();
  model.nodes_per_element = npe;
  model.quadrature_points_per_element = nq;
  model.element_nodes.resize(model.n_elements * npe);
  model.shape_gradients.resize(model.n_elements * nq * npe * 3);
  model.jxw.resize(model.n_elements * nq);
  if (enhanced) model.enhanced_gradients.resize(model.n_elements * nq * 9);
  model.element_corners.resize(model.n_elements * 8);
  model.lumped_mass.assign(model.n_nodes, 0.0);
  model.outer_surface_weights.assign(model.n_nodes, 0.0);
  model.leading_face_weights.assign(model.n_nodes, 0.0);
  std::vector<char> on_outer(model.n_nodes, 0), on_leading(model.n_nodes, 0), on_trailing(model.n_nodes, 0);

  static constexpr unsigned vtk_from_dealii[8] = {0, 1, 3, 2, 4, 5, 7, 6};
  std::vector<dealii::types::global_dof_index> dofs(fe.n_dofs_per_cell());
  double volume = 0.0;
  std::size_t e = 0;
  for (const auto& cell : dof_handler.active_cell_iterators()) {
    cell->get_dof_indices(dofs);
    std::uint32_t* nodes = &model.element_nodes[e * npe];
    for (unsigned i = 0; i < fe.n_dofs_per_cell(); ++i) {
      const auto [component, shape] = fe.system_to_component_index(i);
      if (dofs[i] % 3 != component)
        throw std::logic_error("pipe mesh: degrees of freedom are not numbered node by node");
      if (component == 0) nodes[shape] = std::uint32_t(dofs[i] / 3);
    }
    for (unsigned c = 0; c < 8; ++c) model.element_corners[8 * e + c] = nodes[vtk_from_dealii[c]];

    values.reinit(typename dealii::Triangulation<3>::cell_iterator(cell));
    for (unsigned q = 0; q < nq; ++q) {
      model.jxw[e * nq + q] = values.JxW(q);
      volume += values.JxW(q);
      for (unsigned a = 0; a < npe; ++a) {
        const auto gradient = values.shape_grad(a, q);
        for (unsigned d = 0; d < 3; ++d) model.shape_gradients[((e * nq + q) * npe + a) * 3 + d] = gradient[d];
        model.lumped_mass[nodes[a]] += density * values.shape_value(a, q) * values.JxW(q);  // row sum
      }
    }
    if (enhanced) {
      centre_values.reinit(typename dealii::Triangulation<3>::cell_iterator(cell));
      const double centre_determinant = centre_values.JxW(0) / centre_quadrature.weight(0);
      const auto& centre_inverse = centre_values.inverse_jacobian(0);  // d xi_k / dX_J at the centre
      for (unsigned q = 0; q < nq; ++q) {
        const double determinant = values.JxW(q) / quadrature.weight(q);
        const Point<3>& xi = quadrature.point(q);  // unit cell [0, 1]^3
        for (unsigned k = 0; k < 3; ++k) {
          // N_k = 1 - s^2 with s = 2 xi_k - 1: dN_k/dxi_k = -4 s.
          const double slope = -4.0 * (2.0 * xi[k] - 1.0) * centre_determinant / determinant;
          for (unsigned d = 0; d < 3; ++d)
            model.enhanced_gradients[((e * nq + q) * 3 + k) * 3 + d] = slope * centre_inverse[k][d];
        }
      }
    }
    for (unsigned f = 0; f < dealii::GeometryInfo<3>::faces_per_cell; ++f) {
      if (!cell->face(f)->at_boundary()) continue;
      const FaceKind kind = classify_face(cell->face(f)->center(), cell->face(f)->vertex(0), geometry);
      if (kind == FaceKind::inner) continue;
      face_values.reinit(typename dealii::Triangulation<3>::cell_iterator(cell), f);
      std::vector<double>& weights =
          kind == FaceKind::outer ? model.outer_surface_weights : model.leading_face_weights;
      std::vector<char>& flags = kind == FaceKind::outer ? on_outer
                                 : kind == FaceKind::leading ? on_leading : on_trailing;
      for (unsigned fd = 0; fd < scalar_fe.n_dofs_per_face(); ++fd) {
        const unsigned a = scalar_fe.face_to_cell_index(fd, f);
        flags[nodes[a]] = 1;
        if (kind == FaceKind::trailing) continue;
        for (unsigned q = 0; q < face_quadrature.size(); ++q)
          weights[nodes[a]] += face_values.shape_value(a, q) * face_values.JxW(q);
      }
    }
    ++e;
  }
  for (std::size_t n = 0; n < model.n_nodes; ++n) {
    if (on_leading[n]) model.leading_end_nodes.push_back(std::uint32_t(n));
    if (on_trailing[n]) model.trailing_end_nodes.push_back(std::uint32_t(n));
  }
  model.cross_section_area = volume / geometry.length;
  model.outer_perimeter =
      std::accumulate(model.outer_surface_weights.begin(), model.outer_surface_weights.end(), 0.0) /
      geometry.length;
  build_interface(model, on_outer);
  return model;
}

}  // namespace fdcosim::fe
