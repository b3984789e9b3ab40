#include "recombine/contact_enforcement.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <tuple>
#include <unordered_map>

#include "core/disjoint_sets.h"
#include "core/errors.h"
#include "core/spatial.h"

namespace shapeblend {
namespace {

void check_side(const ContactSide& side, const char* name) {
    if (side.part_node.size() != side.samples.size())
        throw InvalidInput(std::string("build_contact_graph: the ") + name + " has " + std::to_string(side.samples.size()) +
                           " sampled parts but " + std::to_string(side.part_node.size()) + " part nodes");
    const int n = static_cast<int>(side.nodes.size());
    for (const int j : side.part_node)
        if (j < 0 || j >= n)
            throw InvalidInput(std::string("build_contact_graph: a part of the ") + name + " has node " + std::to_string(j) +
                               " of " + std::to_string(n));
    const int P = static_cast<int>(side.samples.size());
    for (const Contact& c : side.contacts) {
        if (c.part_a < 0 || c.part_b < 0 || c.part_a >= P || c.part_b >= P)
            throw InvalidInput(std::string("build_contact_graph: a contact of the ") + name + " names parts out of range");
        for (const int i : c.samples)
            if (i < 0 || i >= side.samples[static_cast<std::size_t>(c.part_a)].points.rows())
                throw InvalidInput(std::string("build_contact_graph: a contact of the ") + name + " names sample " +
                                   std::to_string(i) + " out of range");
    }
}

/// Proximity links (see build_contact_graph) appended to one shape's node contacts.
void link_pieces(const ContactSide& side, double link_distance, std::vector<NodeContact>& contacts) {
    const int n = static_cast<int>(side.nodes.size());
    if (!(link_distance > 0.0) || n < 2) return;
    DisjointSets piece(static_cast<std::size_t>(n));
    for (const NodeContact& c : contacts) piece.unite(c.node, c.partner);
    // Every sample (rest configuration) with its node, in one kd-tree.
    std::vector<int> node_of;
    std::vector<Vector3> at;
    for (int j = 0; j < n; ++j)
        for (const int p : side.nodes[static_cast<std::size_t>(j)].parts) {
            const RowMatrixX3d& points = side.samples[static_cast<std::size_t>(p)].points;
            for (Eigen::Index i = 0; i < points.rows(); ++i)
                at.push_back(side.rotation * points.row(i).transpose() + side.translation), node_of.push_back(j);
        }
    RowMatrixX3d all(static_cast<Eigen::Index>(at.size()), 3);
    for (std::size_t i = 0; i < at.size(); ++i) all.row(static_cast<Eigen::Index>(i)) = at[i].transpose();
    const PointIndex index(all);
    // Candidate links: sample pairs of different pieces within the link distance, nearest first (Kruskal).
    struct Link {
        double d2;
        int a, b;  ///< sample rows
    };
    std::vector<Link> links;
    std::vector<int> near;
    for (std::size_t i = 0; i < at.size(); ++i) {
        near.clear();
        index.within(at[i], link_distance, near);
        for (const int k : near)
            if (static_cast<std::size_t>(k) > i && piece.find(node_of[i]) != piece.find(node_of[static_cast<std::size_t>(k)]))
                links.push_back({(at[i] - at[static_cast<std::size_t>(k)]).squaredNorm(), static_cast<int>(i), k});
    }
    std::sort(links.begin(), links.end(), [](const Link& x, const Link& y) { return x.d2 < y.d2 || (x.d2 == y.d2 && (x.a < y.a || (x.a == y.a && x.b < y.b))); });
    for (const Link& l : links) {
        const int u = node_of[static_cast<std::size_t>(l.a)], v = node_of[static_cast<std::size_t>(l.b)];
        if (!piece.unite(u, v)) continue;
        for (const auto& [from, to, x] : {std::tuple{u, v, at[static_cast<std::size_t>(l.a)]}, std::tuple{v, u, at[static_cast<std::size_t>(l.b)]}}) {
            NodeContact link;
            link.node = from, link.partner = to, link.point = x, link.samples = 1, link.points = {x}, link.proximity = true;
            contacts.push_back(std::move(link));
        }
    }
}

/// Node contacts of one shape (stand-ins filled in later), with proximity links within link_distance.
std::vector<NodeContact> node_contacts(const ContactSide& side, double link_distance) {
    const auto n = static_cast<std::int64_t>(side.nodes.size());
    struct Accumulator {
        Vector3 sum = Vector3::Zero();
        int count = 0;
        std::vector<Vector3> points;
    };
    std::unordered_map<std::int64_t, Accumulator> accumulated;
    for (const Contact& c : side.contacts) {
        const int a = side.part_node[static_cast<std::size_t>(c.part_a)], b = side.part_node[static_cast<std::size_t>(c.part_b)];
        if (a == b || c.samples.empty()) continue;
        Accumulator& acc = accumulated[a * n + b];
        const RowMatrixX3d& points = side.samples[static_cast<std::size_t>(c.part_a)].points;
        for (const int i : c.samples) {
            acc.points.push_back(side.rotation * points.row(i).transpose() + side.translation);
            acc.sum += acc.points.back();
        }
        acc.count += static_cast<int>(c.samples.size());
    }
    std::vector<NodeContact> result;
    result.reserve(accumulated.size());
    for (auto& [key, acc] : accumulated) {
        NodeContact nc;
        nc.node = static_cast<int>(key / n), nc.partner = static_cast<int>(key % n);
        nc.point = acc.sum / acc.count;
        nc.samples = acc.count;
        nc.points = std::move(acc.points);
        result.push_back(nc);
    }
    link_pieces(side, link_distance, result);
    std::sort(result.begin(), result.end(), [](const NodeContact& x, const NodeContact& y) {
        return x.node < y.node || (x.node == y.node && x.partner < y.partner);
    });
    const auto find = [&](int node, int partner) {
        const auto it = std::lower_bound(result.begin(), result.end(), std::pair{node, partner},
                                         [](const NodeContact& c, const std::pair<int, int>& k) {
                                             return c.node < k.first || (c.node == k.first && c.partner < k.second);
                                         });
        return it != result.end() && it->node == node && it->partner == partner ? static_cast<int>(it - result.begin()) : -1;
    };
    for (NodeContact& c : result) c.reverse = find(c.partner, c.node);
    return result;
}

/// Evenly strided samples of one node (rest configuration), at most `limit`: #S×3.
RowMatrixX3d strided_samples(const ContactSide& side, int node, int limit) {
    const MatchedNode& m = side.nodes[static_cast<std::size_t>(node)];
    Eigen::Index total = 0;
    for (const int p : m.parts) total += side.samples[static_cast<std::size_t>(p)].points.rows();
    const Eigen::Index stride = std::max<Eigen::Index>(1, (total + limit - 1) / std::max(1, limit));
    RowMatrixX3d result((total + stride - 1) / stride, 3);
    Eigen::Index index = 0, row = 0;
    for (const int p : m.parts) {
        const RowMatrixX3d& points = side.samples[static_cast<std::size_t>(p)].points;
        for (Eigen::Index i = 0; i < points.rows(); ++i, ++index)
            if (index % stride == 0)
                result.row(row++) = (side.rotation * points.row(i).transpose() + side.translation).transpose();
    }
    return result;
}

/// A node's strided samples with a kd-tree over them, built on first use.
struct NodeSamples {
    RowMatrixX3d points;
    std::unique_ptr<PointIndex> index;
};

}  // namespace

ContactGraph build_contact_graph(const ContactSide& source, const ContactSide& target, double contact_distance,
                                 const NodeContactOptions& options) {
    check_side(source, "source");
    check_side(target, "target");
    if (source.nodes.size() != target.nodes.size())
        throw InvalidInput("build_contact_graph: the source has " + std::to_string(source.nodes.size()) +
                           " finest nodes but the target " + std::to_string(target.nodes.size()) + "; match them first");
    if (!(contact_distance >= 0.0) || !std::isfinite(contact_distance))
        throw InvalidInput("build_contact_graph: the contact distance must be finite and non-negative");
    ContactGraph g;
    g.contact_distance = contact_distance;
    const std::array<const ContactSide*, 2> sides = {&source, &target};
    const int n = static_cast<int>(source.nodes.size());
    for (int s = 0; s < 2; ++s) {
        g.contacts[static_cast<std::size_t>(s)] =
            node_contacts(*sides[static_cast<std::size_t>(s)], options.relative_link_distance * contact_distance);
        g.of_node[static_cast<std::size_t>(s)].assign(static_cast<std::size_t>(n), {});
        for (std::size_t i = 0; i < g.contacts[static_cast<std::size_t>(s)].size(); ++i)
            g.of_node[static_cast<std::size_t>(s)][static_cast<std::size_t>(g.contacts[static_cast<std::size_t>(s)][i].node)]
                .push_back(static_cast<int>(i));
        for (const MatchedNode& node : sides[static_cast<std::size_t>(s)]->nodes) {
            g.centre[static_cast<std::size_t>(s)].push_back(node.frame.centre);
            g.area[static_cast<std::size_t>(s)].push_back(node.area);
        }
    }
    // Stand-ins: node A of shape s attaching to the other shape's node at slot B.
    for (int s = 0; s < 2; ++s) {
        const ContactSide& own = *sides[static_cast<std::size_t>(s)];
        const ContactSide& other = *sides[static_cast<std::size_t>(1 - s)];
        std::vector<NodeSamples> stand_ins(static_cast<std::size_t>(n));
        for (NodeContact& c : g.contacts[static_cast<std::size_t>(s)]) {
            const Vector3 facing = c.reverse >= 0 ? g.contacts[static_cast<std::size_t>(s)][static_cast<std::size_t>(c.reverse)].point
                                                  : c.point;
            const EigenTransform& from = own.nodes[static_cast<std::size_t>(c.partner)].frame;
            const EigenTransform& to = other.nodes[static_cast<std::size_t>(c.partner)].frame;
            const Vector3 carried = to.inverse(from.apply(facing));
            NodeSamples& stand_in = stand_ins[static_cast<std::size_t>(c.partner)];
            if (!stand_in.index) {
                stand_in.points = strided_samples(other, c.partner, options.stand_in_samples);
                stand_in.index = std::make_unique<PointIndex>(stand_in.points);
            }
            const PointIndex::Hit nearest = stand_in.index->nearest(carried);
            c.stand_in = nearest.index >= 0 ? Vector3(stand_in.points.row(nearest.index).transpose()) : carried;
        }
    }
    return g;
}

namespace {

/// Whether shape s's node at slot j is present, for a choice of slots (1: the target's node).
struct Presence {
    const std::vector<char>& from_target;
    bool operator()(int s, int j) const { return (from_target[static_cast<std::size_t>(j)] != 0) == (s == 1); }
};

/// Where a node meets a node of the other shape: its contact sample nearest to the contact point (the
/// mean of the samples, which lies off the surface where the contact is a ring or a curved band), so
/// that a satisfied cross-shape spring puts a point of the node's surface onto the other's (issue 12
/// item 2: the gap closes, not only the means meet).
Vector3 on_surface(const NodeContact& c) {
    const Vector3* best = nullptr;
    for (const Vector3& p : c.points)
        if (!best || (p - c.point).squaredNorm() < (*best - c.point).squaredNorm()) best = &p;
    return best ? *best : c.point;
}

/// §3.2.3's wishes of every present node: bidirectional springs into `springs`, unidirectional wishes
/// (a node's contact point to its stand-in point on the other shape's node) returned.
std::vector<ContactSpring> collect_springs(const ContactGraph& g, const Presence& present, std::vector<ContactSpring>& springs) {
    std::vector<ContactSpring> wishes;
    for (int s = 0; s < 2; ++s) {
        const auto& contacts = g.contacts[static_cast<std::size_t>(s)];
        const auto& other = g.contacts[static_cast<std::size_t>(1 - s)];
        for (const NodeContact& c : contacts) {
            if (!present(s, c.node)) continue;
            if (present(s, c.partner)) {
                if (c.reverse >= 0 && c.node < c.partner) {
                    const NodeContact& r = contacts[static_cast<std::size_t>(c.reverse)];
                    springs.push_back({s, c.node, s, c.partner, c.point, r.point, r.point - c.point, true, c.samples});
                } else if (c.reverse < 0) {
                    // The partner has no samples in this contact (a coarse sampling of a large part):
                    // tie the node's contact point to the same point of the partner.
                    springs.push_back({s, c.node, s, c.partner, c.point, c.point, Vector3::Zero(), true, c.samples});
                }
                continue;
            }
            // The partner is absent: the stand-in is the other shape's node at its slot. Does it
            // want this node back (its own partner at this slot being absent too)?
            int back = -1;
            for (const int i : g.of_node[static_cast<std::size_t>(1 - s)][static_cast<std::size_t>(c.partner)])
                if (other[static_cast<std::size_t>(i)].partner == c.node) back = i;
            if (back >= 0) {
                if (s == 0)
                    springs.push_back({0, c.node, 1, c.partner, on_surface(c), on_surface(other[static_cast<std::size_t>(back)]),
                                       Vector3::Zero(), true, c.samples + other[static_cast<std::size_t>(back)].samples});
            } else {
                wishes.push_back({s, c.node, 1 - s, c.partner, on_surface(c), c.stand_in, Vector3::Zero(), false, c.samples});
            }
        }
    }
    return wishes;
}

/// The unidirectional wishes that link two nodes not yet linked (by bidirectional springs or wishes
/// accepted before, largest contact first) become springs, the others conflict. `linked` (#2·slots,
/// node s·n + j) holds the linked sets.
void accept_wishes(std::vector<ContactSpring> wishes, int n, DisjointSets& linked, ContactSolution& out) {
    const auto id = [n](int s, int j) { return s * n + j; };
    for (const ContactSpring& e : out.springs) linked.unite(id(e.shape_a, e.node_a), id(e.shape_b, e.node_b));
    std::stable_sort(wishes.begin(), wishes.end(), [](const ContactSpring& a, const ContactSpring& b) { return a.samples > b.samples; });
    for (const ContactSpring& e : wishes) {
        if (linked.unite(id(e.shape_a, e.node_a), id(e.shape_b, e.node_b))) out.springs.push_back(e);
        else out.conflicting.push_back(e);
    }
}

/// The present node of largest area of every linked set stays fixed (#2·slots flags).
std::vector<char> pin_largest(const ContactGraph& g, const Presence& present, DisjointSets& linked) {
    const int n = g.slot_count();
    std::vector<int> anchor(static_cast<std::size_t>(2 * n), -1);
    for (int s = 0; s < 2; ++s)
        for (int j = 0; j < n; ++j) {
            if (!present(s, j)) continue;
            const int r = linked.find(s * n + j);
            const int a = anchor[static_cast<std::size_t>(r)];
            if (a < 0 || g.area[static_cast<std::size_t>(s)][static_cast<std::size_t>(j)] >
                             g.area[static_cast<std::size_t>(a / n)][static_cast<std::size_t>(a % n)])
                anchor[static_cast<std::size_t>(r)] = s * n + j;
        }
    std::vector<char> pinned(static_cast<std::size_t>(2 * n), 0);
    for (const int a : anchor)
        if (a >= 0) pinned[static_cast<std::size_t>(a)] = 1;
    return pinned;
}

/// Jacobi iterations with successive over-relaxation: each spring's violation split between its two
/// ends (all to the free one next to a pinned node), each node moved by ω times the mean of its
/// corrections, until every spring is within tolerance or nothing moves. Translations per node (#2·slots).
std::vector<Vector3> relax_springs(const ContactGraph& g, const std::vector<char>& pinned,
                                   const ContactEnforcementOptions& options, ContactSolution& out) {
    const int n = g.slot_count();
    const auto id = [n](int s, int j) { return s * n + j; };
    std::vector<Vector3> t(static_cast<std::size_t>(2 * n), Vector3::Zero()), correction(t.size());
    std::vector<int> count(t.size());
    const double tolerance = options.relative_tolerance * g.contact_distance;
    for (out.iterations = 0;; ++out.iterations) {
        std::fill(correction.begin(), correction.end(), Vector3::Zero());
        std::fill(count.begin(), count.end(), 0);
        double worst = 0.0;
        for (const ContactSpring& e : out.springs) {
            const int a = id(e.shape_a, e.node_a), b = id(e.shape_b, e.node_b);
            const Vector3 d = (e.point_b + t[static_cast<std::size_t>(b)]) - (e.point_a + t[static_cast<std::size_t>(a)]) - e.rest;
            worst = std::max(worst, d.norm());
            const double wa = pinned[static_cast<std::size_t>(a)] ? 0.0 : 1.0, wb = pinned[static_cast<std::size_t>(b)] ? 0.0 : 1.0;
            if (wa + wb == 0.0) continue;
            correction[static_cast<std::size_t>(a)] += d * (wa / (wa + wb));
            correction[static_cast<std::size_t>(b)] -= d * (wb / (wa + wb));
            ++count[static_cast<std::size_t>(a)], ++count[static_cast<std::size_t>(b)];
        }
        out.residual = worst;
        if (worst <= tolerance || out.iterations >= options.max_iterations) break;
        double moved = 0.0;
        for (std::size_t i = 0; i < t.size(); ++i)
            if (count[i] > 0 && !pinned[i]) {
                const Vector3 step = options.omega * correction[i] / count[i];
                t[i] += step;
                moved = std::max(moved, step.norm());
            }
        if (moved <= tolerance) break;  // converged to the least-squares compromise of conflicting springs
    }
    return t;
}

/// Where each absent node collapses: its largest contact's attachment (the partner's contact point
/// facing it when the partner is present, else the stand-in point), moved with that node; a node
/// without contacts collapses to its centre moved with its counterpart.
void collapse_points(const ContactGraph& g, const Presence& present, ContactSolution& out) {
    const int n = g.slot_count();
    for (int s = 0; s < 2; ++s) {
        const auto& contacts = g.contacts[static_cast<std::size_t>(s)];
        for (int j = 0; j < n; ++j) {
            if (present(s, j)) continue;
            const NodeContact* best = nullptr;
            for (const int i : g.of_node[static_cast<std::size_t>(s)][static_cast<std::size_t>(j)])
                if (!best || contacts[static_cast<std::size_t>(i)].samples > best->samples) best = &contacts[static_cast<std::size_t>(i)];
            Vector3& point = out.collapse[static_cast<std::size_t>(s)][static_cast<std::size_t>(j)];
            if (!best) {
                point = g.centre[static_cast<std::size_t>(s)][static_cast<std::size_t>(j)] +
                        out.translation[static_cast<std::size_t>(1 - s)][static_cast<std::size_t>(j)];
            } else if (present(s, best->partner)) {
                const Vector3 facing = best->reverse >= 0 ? contacts[static_cast<std::size_t>(best->reverse)].point : best->point;
                point = facing + out.translation[static_cast<std::size_t>(s)][static_cast<std::size_t>(best->partner)];
            } else {
                point = best->stand_in + out.translation[static_cast<std::size_t>(1 - s)][static_cast<std::size_t>(best->partner)];
            }
        }
    }
}

}  // namespace

ContactSolution enforce_contacts(const ContactGraph& g, const std::vector<char>& from_target,
                                 const ContactEnforcementOptions& options) {
    const int n = g.slot_count();
    if (static_cast<int>(from_target.size()) != n)
        throw InvalidInput("enforce_contacts: " + std::to_string(from_target.size()) + " slot choices for " +
                           std::to_string(n) + " slots");
    if (!(options.omega > 0.0 && options.omega < 2.0))
        throw InvalidInput("enforce_contacts: omega is " + std::to_string(options.omega) + "; it must lie in (0, 2)");
    const Presence present{from_target};
    ContactSolution out;
    out.from_target = from_target;
    for (int s = 0; s < 2; ++s) {
        out.translation[static_cast<std::size_t>(s)].assign(static_cast<std::size_t>(n), Vector3::Zero());
        out.collapse[static_cast<std::size_t>(s)].assign(static_cast<std::size_t>(n), Vector3::Zero());
    }
    if (options.enabled) {
        // The springs: bidirectional wishes all, unidirectional ones as a forest over them.
        std::vector<ContactSpring> wishes = collect_springs(g, present, out.springs);
        DisjointSets linked(static_cast<std::size_t>(2 * n));
        accept_wishes(std::move(wishes), n, linked, out);
        // Solve with the largest node of every linked set pinned.
        const std::vector<Vector3> t = relax_springs(g, pin_largest(g, present, linked), options, out);
        for (int s = 0; s < 2; ++s)
            for (int j = 0; j < n; ++j)
                if (present(s, j)) out.translation[static_cast<std::size_t>(s)][static_cast<std::size_t>(j)] = t[static_cast<std::size_t>(s * n + j)];
    }
    collapse_points(g, present, out);
    return out;
}

}  // namespace shapeblend
