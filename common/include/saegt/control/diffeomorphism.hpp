#pragma once
/// @file
/// The purging diffeomorphism of polygonal obstacles onto disks (Vasilopoulos et al. 2021, after
/// Arslan & Koditschek; design note reactive-navigation.md Part B, convex-piece variant): each
/// obstacle is a tree of convex pieces; evaluated leaves first, every node maps its piece onto
/// its parent's shared edge (children) or the root onto a disk, through
///   h_i(x) = x + σ(x) (ν(x) - 1) (x - c),
///   Dh_i(x) = [1 + σ(ν - 1)] I + (ν - 1)(x - c) ∇σᵀ + σ (x - c) ∇νᵀ,
/// with R-function implicit functions β (outside the augmented polygon A) and γ (inside the collar
/// C), switches σ_β, σ_γ and σ = σ_γσ_β / (σ_γσ_β + 1 - σ_β).
///
/// Status (issue #4 in progress): evaluation (h, Dh, model disks) and the construction of a tree
/// from convex pieces of one interior obstacle with mitred collars clipped to the workspace are
/// implemented and tested; collars are not yet clipped against other pieces or obstacles (needed
/// when trees have more than one level below a node or when obstacles are close), boundary
/// obstacles are not built yet.

#include <vector>

#include "saegt/control/local_free_space.hpp"
#include "saegt/core/types.hpp"

namespace saegt::control {

/// Parameters of the construction (lengths in metres).
struct DiffeoParams {
  double p = 20.0;           ///< R-function exponent, an even number >= 2
  double epsilon = 0.4;      ///< β-switch cut-off distance, > 0
  double collar = 0.4;       ///< collar width ϵ̃, > 0
  double mu1 = 0.8;          ///< β-switch shape, > 0
  double mu2 = 0.05;         ///< γ-switch shape, > 0
  double root_radius = 0.8;  ///< model disk radius as a fraction of the root centre's clearance
  double ray_offset = 0.05;  ///< child centre: start of the ray into the parent, metres
  /// @throws core::ConfigError naming `diffeo.<field>`.
  void validate() const;
};

/// An inward half-plane s(x) = n·(x - a) >= 0 (n a unit vector).
struct InwardHalfPlane {
  core::Vec2 n;
  core::Vec2 a;
  double operator()(core::Vec2 x) const { return n.x * (x.x - a.x) + n.y * (x.y - a.y); }
};

/// One node of an obstacle tree.
struct DiffeoNode {
  core::Vec2 c;      ///< centre
  double rho = 0.0;  ///< model disk radius (interior root), 0 otherwise
  bool root = false;
  core::Vec2 n_e;                          ///< inward normal of the shared edge (children)
  core::Vec2 v0;                           ///< first end point of the shared edge (children)
  std::vector<InwardHalfPlane> augmented;  ///< A (β)
  std::vector<InwardHalfPlane> collar;     ///< C (γ)
};

/// h(x) and Dh(x).
struct DiffeoValue {
  core::Vec2 y;
  double j[2][2] = {{1, 0}, {0, 1}};  ///< row-major Jacobian
  double det() const { return j[0][0] * j[1][1] - j[0][1] * j[1][0]; }
  bool finite() const;
};

/// The composition of the node maps of every obstacle (nodes in evaluation order).
class Diffeomorphism {
 public:
  Diffeomorphism() = default;
  Diffeomorphism(std::vector<DiffeoNode> nodes, DiffeoParams params);

  /// Builds the tree of one interior obstacle from its convex pieces (counter-clockwise; pieces
  /// sharing a full edge are adjacent; the largest piece is the root) and appends its nodes.
  /// Collars are the mitred ϵ̃-offsets of the augmented polygons, cut by the wedge and clipped to
  /// the workspace. @throws core::ConfigError when the pieces are not edge-connected.
  void add_interior_obstacle(const std::vector<ConvexPolygon>& pieces,
                             const geometry::Box& workspace);

  /// h(x) and Dh(x). O(nodes * halfplanes); exactly the identity outside every support.
  DiffeoValue eval(core::Vec2 x) const;

  const std::vector<DiffeoNode>& nodes() const { return nodes_; }
  const DiffeoParams& params() const { return params_; }

 private:
  DiffeoValue eval_node(const DiffeoNode& node, core::Vec2 x) const;

  std::vector<DiffeoNode> nodes_;
  DiffeoParams params_;
};

}  // namespace saegt::control
