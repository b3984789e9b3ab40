#pragma once
/// Contact enforcement of Jain et al. 2012 §3.2.3: a mass-spring system over the instantiated
/// nodes, solved Jacobi-style with successive over-relaxation [MHHR07]; nodes move rigidly by a
/// translation each.
#include <array>
#include <span>
#include <vector>

#include "analysis/contacts.h"
#include "analysis/sampling.h"
#include "recombine/hierarchy_matching.h"

namespace shapeblend {

/// The contact of finest node `node` with finest node `partner` of the same shape (both are slot
/// indices, node ≠ partner). Points are in the shape's rest configuration (the target placed).
struct NodeContact {
    int node = -1, partner = -1;
    /// The node's contact point: the mean of all samples of its parts in contact with parts of the
    /// partner (the pooled C_{i,j,k}, §3.2.3).
    Vector3 point = Vector3::Zero();
    /// Where `node` attaches to the *other* shape's node at slot `partner` (the stand-in for its
    /// partner): the partner's own contact point facing `node`, carried into the stand-in's local
    /// frame (p ↦ T_stand-in⁻¹ T_partner p, §3.1 eigen-transformations) and snapped to the nearest
    /// of (at most NodeContactOptions::stand_in_samples of) the stand-in's samples.
    Vector3 stand_in = Vector3::Zero();
    int samples = 0;   ///< contact samples (the contact's size; the larger wins where one must choose)
    std::vector<Vector3> points;  ///< #samples: those samples themselves (rest configuration), whose mean is `point`
    /// Not a contact but a proximity link (see build_contact_graph): `point` is the node's sample nearest to
    /// a piece of the shape that no contact joins to it.
    bool proximity = false;
    int reverse = -1;  ///< index of the contact (partner → node) in the same list
};

/// Per shape (0 = source, 1 = target): its node contacts and node data, slots as node indices.
struct ContactGraph {
    std::array<std::vector<NodeContact>, 2> contacts;       ///< sorted by (node, partner)
    std::array<std::vector<std::vector<int>>, 2> of_node;   ///< #slots: indices into contacts[s] of each node's contacts
    std::array<std::vector<Vector3>, 2> centre;             ///< #slots: node centres (frame centres)
    std::array<std::vector<double>, 2> area;                ///< #slots
    double contact_distance = 0.0;  ///< world units: the gap below which two surfaces touch
    int slot_count() const { return static_cast<int>(centre[0].size()); }
};

/// One shape's data for build_contact_graph. Samples are moved by x ↦ rotation·x + translation
/// into the rest configuration (identity for the source, the placement for the target).
struct ContactSide {
    std::span<const Contact> contacts;      ///< ShapeAnalysis::contacts (both directions)
    std::span<const PartSamples> samples;   ///< #P
    std::span<const int> part_node;         ///< #P: finest matched node (slot) of each part
    std::span<const MatchedNode> nodes;     ///< the finest level of the matched hierarchy
    Matrix3 rotation = Matrix3::Identity();
    Vector3 translation = Vector3::Zero();
};

struct NodeContactOptions {
    int stand_in_samples = 2048;  ///< samples of a stand-in node searched when snapping (evenly strided)
    /// Proximity links join pieces closer than this × the contact distance (10: 1 % of the diagonal, the
    /// distance below which the quality benchmark counts two pieces as one cluster); 0: none.
    double relative_link_distance = 10.0;
};

/// Node contacts of both shapes from their part contacts. contact_distance: world units.
/// Issue 12 item 2, beyond §3.2.3: pieces of a shape that no contact joins (a gear modelled a little
/// below the fuselage) would keep their place while the nodes around them move. So the pieces (sets
/// of nodes joined by contacts) closer than the link distance are joined by *proximity links*, a
/// minimum spanning forest over their closest sample pairs (CGAL kd-tree, Kruskal): a node contact
/// in each direction, one sample each, marked `proximity`, enforced like any other contact (so the
/// piece follows its neighbour, or its neighbour's stand-in) but not reported as a gap.
/// \throws InvalidInput for mismatched arrays, or nodes that do not cover the slots.
ContactGraph build_contact_graph(const ContactSide& source, const ContactSide& target, double contact_distance,
                                 const NodeContactOptions& options = {});

struct ContactEnforcementOptions {
    bool enabled = true;  ///< false: every node stays where it is in its own shape
    double omega = 1.5;   ///< over-relaxation factor, in (0, 2)
    int max_iterations = 2000;
    /// Stop when every spring is within this × the contact distance of its rest, or when no node
    /// moves by more than that in an iteration (bidirectional springs that contradict each other
    /// leave the least-squares compromise, see enforce_contacts).
    double relative_tolerance = 1e-4;

    bool operator==(const ContactEnforcementOptions&) const = default;
};

/// A zero-length spring between two contact masses: mass a on node (shape_a, node_a) at point_a,
/// mass b on (shape_b, node_b) at point_b (rest positions); it wants
/// (point_b + t_b) − (point_a + t_a) = rest.
struct ContactSpring {
    int shape_a = 0, node_a = -1, shape_b = 0, node_b = -1;
    Vector3 point_a = Vector3::Zero(), point_b = Vector3::Zero();
    Vector3 rest = Vector3::Zero();  ///< the offset of the two contact points in their own shape (same shape); 0 across shapes
    bool bidirectional = true;       ///< both nodes want the contact; false: only node a does
    int samples = 0;
};

/// The layout at one weight.
struct ContactSolution {
    std::vector<char> from_target;                    ///< #slots: the choice solved for (1 = the target's node)
    std::array<std::vector<Vector3>, 2> translation;  ///< per shape, #slots: translation of each present node (0 if absent)
    std::array<std::vector<Vector3>, 2> collapse;     ///< per shape, #slots: the point an absent node collapses to
    std::vector<ContactSpring> springs;               ///< enforced springs
    std::vector<ContactSpring> conflicting;           ///< unidirectional wishes left out (see enforce_contacts)
    int iterations = 0;
    double residual = 0.0;  ///< the largest |(p_b + t_b) − (p_a + t_a) − rest| after solving (world units)
};

/// §3.2.3 at one weight. from_target: #slots, 1 where the slot instantiates the target's node.
///
/// Masses: one per present node (its centre) and one per node contact; centre-to-contact springs
/// keep their length, which with rigid nodes means each node moves by one translation t.
/// Wishes: a present node wants each contact partner of its own shape; where that partner is absent
/// it wants the other shape's node matched with it (the stand-in). A wish of A for B is
/// *bidirectional* when B wants A too: both of one shape (spring between their own contact points,
/// at rest in that shape's configuration), or A's partner is absent and replaced by B while B's
/// partner is absent and replaced by A (spring between A's and B's contact points, rest 0). Other
/// wishes are *unidirectional*: A's contact point to its stand-in point on B. Springs across the two
/// shapes attach A's contact sample nearest to its contact point (not the mean itself, which lies off
/// the surface where a contact is a ring or a curved band), so a satisfied one puts surface on surface.
/// Conflict: a unidirectional wish conflicts when its two nodes are already linked, directly or
/// through other nodes, by bidirectional springs or by unidirectional springs accepted before it
/// (largest contact first): their relative position is then decided, and one more spring could
/// only pull against it. So the accepted unidirectional springs add a forest to the bidirectional
/// graph and never fight it.
/// Bidirectional springs are all kept, as in the paper, even where they contradict one another
/// (a cycle of them whose rest offsets do not add up, e.g. a source forearm touching the source
/// torso at rest while also wanting the end of a longer target upper arm): the solver then ends at
/// the least-squares compromise and `residual` reports the largest remaining violation.
/// Solve: in every connected set of nodes the one of largest area stays fixed (t = 0); the others
/// move by Jacobi iterations with successive over-relaxation: each spring's violation is split
/// between its two ends (all to the free one next to a fixed node), each node moves by ω times the
/// mean of its corrections. All springs of one shape's own configuration are at rest, so w = 0 and
/// w = 1 give zero translations exactly.
/// Collapse point of an absent node: its largest contact's attachment, i.e. the partner's contact
/// point facing it when the partner is present, else the stand-in point on the partner's stand-in,
/// moved with that node; a node without contacts collapses to its centre moved with its counterpart.
ContactSolution enforce_contacts(const ContactGraph& graph, const std::vector<char>& from_target,
                                 const ContactEnforcementOptions& options = {});

}  // namespace shapeblend
