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
/// Construction: interior obstacles (root = largest piece, model disk of radius 0.8 x the root
/// centre's clearance) and boundary pockets (root = the piece with the longest edge on the
/// workspace border, centre just outside it, ρ = 0: the pocket is squeezed onto the border).
/// Collars are mitred ϵ̃-offsets of the augmented polygons, cut by the wedge, clipped to the
/// workspace, and halved (up to 8 times) until they miss every other piece of every obstacle
/// except the node's parent (the design note's ϵ̃-halving, with convex collars kept convex).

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
  core::Vec2 c;                     ///< centre
  bool boundary = false;            ///< root of a boundary pocket (ρ = 0, c outside W)
  int obstacle = 0;                 ///< obstacle number
  int piece = 0;                    ///< this node's piece (index into pieces())
  int parent_piece = -1;            ///< parent's piece, -1 for roots
  double collar_width = 0.0;        ///< ϵ̃ actually used
  geometry::Box collar_box;         ///< bounding box of the collar (the node's support)
  ConvexPolygon augmented_polygon;  ///< A's vertices
  double rho = 0.0;                 ///< model disk radius (interior root), 0 otherwise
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
  /// The same for an obstacle touching the workspace border along one chain (a pocket).
  void add_boundary_obstacle(const std::vector<ConvexPolygon>& pieces,
                             const geometry::Box& workspace);
  /// Shrinks collars that overlap pieces other than their own and their parent's. Call once
  /// after every obstacle was added. O(nodes * pieces * halvings).
  void separate_collars();
  /// Model disks (centre, radius) of the interior obstacles.
  std::vector<std::pair<core::Vec2, double>> model_disks() const;

  /// h(x) and Dh(x). O(nodes) box tests plus O(halfplanes) for the nodes whose collar box
  /// contains the point; exactly the identity outside every support.
  DiffeoValue eval(core::Vec2 x) const;

  const std::vector<DiffeoNode>& nodes() const { return nodes_; }
  const std::vector<ConvexPolygon>& pieces() const { return pieces_; }
  const DiffeoParams& params() const { return params_; }

 private:
  DiffeoValue eval_node(const DiffeoNode& node, core::Vec2 x) const;
  void add_obstacle(const std::vector<ConvexPolygon>& pieces, const geometry::Box& workspace,
                    bool boundary);
  void set_collar(DiffeoNode& node, double width) const;

  std::vector<DiffeoNode> nodes_;
  std::vector<ConvexPolygon> pieces_;
  geometry::Box workspace_{};
  int obstacles_ = 0;
  DiffeoParams params_;
};

}  // namespace saegt::control

namespace saegt::control {

/// Parameters of the diffeomorphic controller.
struct DiffeoControlParams {
  double gain = 1.0;            ///< k, 1/s (the step uses min(k, 1/dt) so that y stays in LF)
  double max_speed = 0.5;       ///< m/s, > 0 (saturation keeps the direction)
  double det_min = 1e-3;        ///< det Dh below this is a fault
  int max_shield_halvings = 6;  ///< halvings before the step is refused (a fault)
};

/// One period of the diffeomorphic controller.
struct DiffeoStep {
  core::Vec2 velocity;      ///< physical velocity, m/s
  int shield_halvings = 0;  ///< halvings the shield needed
  bool fault = false;       ///< non-finite values, det Dh < det_min, empty LF or refused step
  const char* reason = "";  ///< why, when fault
  ConvexPolygon model_free_space;  ///< LF(y) in model space
};

/// y = h(x); LF(y) = W ∩ bisector half-planes to the closest point of every model disk (and the
/// point obstacles of boundary roots); u = -k (y - Π_LF(y*)); ẋ = Dh(x)^-1 u, saturated; shielded
/// so that x + ẋ dt ends strictly inside `safe`. O(nodes * halfplanes + disks + |safe|).
DiffeoStep diffeo_step(const Diffeomorphism& h, core::Vec2 x, core::Vec2 model_goal, double dt,
                       const geometry::Box& workspace, const geometry::PolygonWithHoles& safe,
                       const DiffeoControlParams& params);

}  // namespace saegt::control
