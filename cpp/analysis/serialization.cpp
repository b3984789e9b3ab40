/// The binary form of a ShapeAnalysis (shape_analysis.h: to_bytes / from_bytes).
///
/// Format version 3 (version 2 held contacts found only at triangles carrying a sample of the other part;
/// version 1 samples drawn with std::uniform_real_distribution, which differs between standard libraries,
/// and frames of Eigen's closed-form 3×3 eigensolver). Every number is little-endian; i32/i64/u8/u32/u64 are integers of that many
/// bits, f64 IEEE-754 doubles; "n ×" repeats what follows. Counts are u32.
///
///   header    "SBAN" | u32 version = 3 | u64 mesh_hash (shape_hash of the analysed shape)
///   options   u8 segmentation (0 given, 1 loose, 2 automatic) | i32 sdf.part_count | f64 sdf.smoothing_lambda
///             | f64 sampling.relative_spacing | i32 min_samples | i32 max_samples | u64 sampling.seed
///             | f64 contacts.relative_distance
///             | f64 min_support | i32 trials | f64 position_tolerance | f64 eigenvalue_tolerance
///             | f64 shape_tolerance | u64 symmetry.seed
///             | f64 near_plane | f64 size_exception | i32 max_levels
///   sizes     u32 F (faces) | u32 T (triangles) | u32 P (parts)
///   parts     F × i32 face_parts | P × i64 part_labels | f64 diagonal | P × f64 areas
///   samples   P × (u32 S | f64 spacing | S × 3 f64 points (row by row) | S × i32 triangles)
///   frames    P × frame,  frame = 3 f64 centre | 9 f64 rotation (row by row) | 3 f64 singular_values
///   contacts  u32 C | C × (i32 part_a | i32 part_b | u32 n | n × i32 samples)
///   adjacency P × (u32 n | n × i32 parts)
///   symmetry  symmetry, symmetry = u8 kind (0 none, 1 reflection, 2 translation, 3 rotation)
///             | 3 f64 normal | 3 f64 point | 3 f64 offset | 3 f64 axis | 3 f64 centre | f64 angle
///             | f64 support | u32 n | n × i32 partner
///   hierarchy u32 L | L × (u32 N | N × (u32 n | n × i32 parts | i32 parent | u32 c | c × i32 children
///             | frame | symmetry | f64 area))
///   timings   6 f64: segmentation, sampling, contacts, symmetry, hierarchy, total (ms)
///   checksum  u64 FNV-1a (64-bit, bytewise: h = (h ⊕ byte) · 0x100000001b3 from 0xcbf29ce484222325)
///             of every byte before it
///
/// from_bytes checks, in this order: magic, version, checksum, mesh hash, then while reading every
/// count against the bytes left and every value (finite numbers, indices in range, parts ascending,
/// each hierarchy level holding every part once, parent/children links agreeing), and that nothing
/// follows the checksum.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

#include "analysis/shape_analysis.h"
#include "core/errors.h"

namespace shapeblend {
namespace {

constexpr char kMagic[4] = {'S', 'B', 'A', 'N'};
constexpr std::uint32_t kVersion = 3;
constexpr std::size_t kHeaderSize = 16;  // magic, version, mesh hash
constexpr std::size_t kChecksumSize = 8;
constexpr const char* kAgain = "; analyse the shape again";

std::uint64_t fnv1a(const char* data, std::size_t size) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (std::size_t i = 0; i < size; ++i) h = (h ^ static_cast<unsigned char>(data[i])) * 0x100000001b3ull;
    return h;
}

// ------------------------------------------------------------------------------------ writing

class Writer {
public:
    std::string bytes;

    void u8(std::uint8_t v) { bytes.push_back(static_cast<char>(v)); }
    void u32(std::uint32_t v) { little(v); }
    void u64(std::uint64_t v) { little(v); }
    void i32(std::int32_t v) { little(static_cast<std::uint32_t>(v)); }
    void i64(std::int64_t v) { little(static_cast<std::uint64_t>(v)); }
    void f64(double v) { little(std::bit_cast<std::uint64_t>(v)); }
    void count(std::size_t n) {
        if (n > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
            throw InvalidInput("the analysis is too large to serialize (a list of " + std::to_string(n) + " items)");
        u32(static_cast<std::uint32_t>(n));
    }
    void ints(const std::vector<int>& values) {
        count(values.size());
        for (const int v : values) i32(v);
    }
    void vec(const Vector3& v) {
        for (int i = 0; i < 3; ++i) f64(v(i));
    }
    void frame(const EigenTransform& t) {
        vec(t.centre);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) f64(t.rotation(r, c));
        vec(t.singular_values);
    }
    void symmetry(const Symmetry& s) {
        u8(static_cast<std::uint8_t>(s.kind));
        vec(s.normal), vec(s.point), vec(s.offset), vec(s.axis), vec(s.centre);
        f64(s.angle), f64(s.support);
        ints(s.partner);
    }

private:
    template <typename U>
    void little(U v) {
        char buffer[sizeof(U)];
        for (std::size_t i = 0; i < sizeof(U); ++i) buffer[i] = static_cast<char>((v >> (8 * i)) & 0xff);
        bytes.append(buffer, sizeof(U));
    }
};

// ------------------------------------------------------------------------------------ reading

/// Reads the fields in order; every failure is an InvalidInput naming what is wrong.
class Reader {
public:
    Reader(const char* data, std::size_t size) : data_(data), left_(size) {}

    [[noreturn]] static void fail(const std::string& what) {
        throw InvalidInput("the cached analysis is damaged: " + what + kAgain);
    }

    std::size_t left() const { return left_; }
    std::uint8_t u8() { return static_cast<std::uint8_t>(take(1)[0]); }
    std::uint32_t u32() { return little<std::uint32_t>(); }
    std::uint64_t u64() { return little<std::uint64_t>(); }
    std::int32_t i32() { return static_cast<std::int32_t>(little<std::uint32_t>()); }
    std::int64_t i64() { return static_cast<std::int64_t>(little<std::uint64_t>()); }
    double f64() { return std::bit_cast<double>(little<std::uint64_t>()); }
    double finite(const char* what) {
        const double v = f64();
        if (!std::isfinite(v)) fail(std::string(what) + " is not a finite number");
        return v;
    }
    /// A count of items of at least `item_size` bytes each, checked against the bytes left (so that
    /// a damaged count never allocates).
    std::size_t count(std::size_t item_size, const char* what) {
        const std::uint32_t n = u32();
        if (n > static_cast<std::uint32_t>(std::numeric_limits<std::int32_t>::max()) ||
            static_cast<std::uint64_t>(n) * item_size > left_)
            fail(std::string("it lists ") + std::to_string(n) + " " + what + " but holds only " +
                 std::to_string(left_) + " more bytes");
        return n;
    }
    /// An index in [lowest, end).
    int index(int lowest, std::size_t end, const char* what) {
        const std::int32_t v = i32();
        if (v < lowest || static_cast<std::int64_t>(v) >= static_cast<std::int64_t>(end))
            fail(std::string(what) + " " + std::to_string(v) + " is out of range [" + std::to_string(lowest) + ", " +
                 std::to_string(end) + ")");
        return v;
    }
    std::vector<int> indices(std::size_t end, const char* what, int lowest = 0) {
        std::vector<int> values(count(4, what));
        for (int& v : values) v = index(lowest, end, what);
        return values;
    }
    Vector3 vec(const char* what) {
        Vector3 v;
        for (int i = 0; i < 3; ++i) v(i) = finite(what);
        return v;
    }
    EigenTransform frame() {
        EigenTransform t;
        t.centre = vec("a frame's centre");
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) t.rotation(r, c) = finite("a frame's rotation");
        t.singular_values = vec("a frame's singular values");
        if (!(t.singular_values.minCoeff() > 0.0)) fail("a frame has a singular value <= 0");
        return t;
    }
    /// subset: the number of parts the symmetry was detected on; P: the shape's part count.
    Symmetry symmetry(std::size_t subset, std::size_t P) {
        Symmetry s;
        const std::uint8_t kind = u8();
        if (kind > static_cast<std::uint8_t>(SymmetryKind::Rotation))
            fail("symmetry kind " + std::to_string(kind) + " is not known");
        s.kind = static_cast<SymmetryKind>(kind);
        s.normal = vec("a symmetry normal"), s.point = vec("a symmetry point"), s.offset = vec("a symmetry offset");
        s.axis = vec("a symmetry axis"), s.centre = vec("a symmetry centre");
        s.angle = finite("a symmetry angle");
        s.support = finite("a symmetry support");
        if (!(s.support >= 0.0 && s.support <= 1.0)) fail("a symmetry support lies outside [0, 1]");
        s.partner = indices(P, "symmetry partners", -1);
        if (!s.partner.empty() && s.partner.size() != subset)
            fail("a symmetry lists " + std::to_string(s.partner.size()) + " partners for " + std::to_string(subset) +
                 " parts");
        return s;
    }

private:
    const char* take(std::size_t n) {
        if (n > left_) fail("it ends early (truncated)");
        const char* p = data_;
        data_ += n, left_ -= n;
        return p;
    }
    template <typename U>
    U little() {
        const char* p = take(sizeof(U));
        U v = 0;
        for (std::size_t i = 0; i < sizeof(U); ++i) v |= static_cast<U>(static_cast<unsigned char>(p[i])) << (8 * i);
        return v;
    }

    const char* data_;
    std::size_t left_;
};

void write_options(Writer& w, const AnalysisOptions& o) {
    w.u8(static_cast<std::uint8_t>(o.segmentation));
    w.i32(o.sdf.part_count), w.f64(o.sdf.smoothing_lambda);
    w.f64(o.sampling.relative_spacing), w.i32(o.sampling.min_samples), w.i32(o.sampling.max_samples);
    w.u64(o.sampling.seed);
    w.f64(o.contacts.relative_distance);
    w.f64(o.symmetry.min_support), w.i32(o.symmetry.trials), w.f64(o.symmetry.position_tolerance);
    w.f64(o.symmetry.eigenvalue_tolerance), w.f64(o.symmetry.shape_tolerance), w.u64(o.symmetry.seed);
    w.f64(o.hierarchy.near_plane), w.f64(o.hierarchy.size_exception), w.i32(o.hierarchy.max_levels);
}

AnalysisOptions read_options(Reader& r) {
    AnalysisOptions o;
    const std::uint8_t segmentation = r.u8();
    if (segmentation > static_cast<std::uint8_t>(PartSource::Automatic))
        Reader::fail("segmentation " + std::to_string(segmentation) + " is not known");
    o.segmentation = static_cast<PartSource>(segmentation);
    o.sdf.part_count = r.i32(), o.sdf.smoothing_lambda = r.f64();
    o.sampling.relative_spacing = r.f64(), o.sampling.min_samples = r.i32(), o.sampling.max_samples = r.i32();
    o.sampling.seed = r.u64();
    o.contacts.relative_distance = r.f64();
    o.symmetry.min_support = r.f64(), o.symmetry.trials = r.i32(), o.symmetry.position_tolerance = r.f64();
    o.symmetry.eigenvalue_tolerance = r.f64(), o.symmetry.shape_tolerance = r.f64(), o.symmetry.seed = r.u64();
    o.hierarchy.near_plane = r.f64(), o.hierarchy.size_exception = r.f64(), o.hierarchy.max_levels = r.i32();
    try {
        validate_options(o);
    } catch (const InvalidInput& e) {
        Reader::fail(std::string("its options are invalid (") + e.what() + ")");
    }
    return o;
}

}  // namespace

std::string to_bytes(const ShapeAnalysis& a, const AnalysisOptions& options) {
    Writer w;
    w.bytes.reserve(1024 + 4 * a.face_parts.size());
    w.bytes.append(kMagic, 4);
    w.u32(kVersion);
    w.u64(a.mesh_hash);
    write_options(w, options);
    w.count(a.face_parts.size()), w.count(static_cast<std::size_t>(std::max(0, a.triangle_count)));
    w.count(a.part_labels.size());
    for (const int p : a.face_parts) w.i32(p);
    for (const std::int64_t label : a.part_labels) w.i64(label);
    w.f64(a.diagonal);
    // Per-part lists are written with the part count, so a mismatch shows up when reading.
    const std::size_t P = a.part_labels.size();
    const auto per_part = [&](std::size_t size, const char* what) {
        if (size != P)
            throw InvalidInput(std::string("cannot serialize an analysis with ") + std::to_string(size) + " " + what +
                               " for " + std::to_string(P) + " parts");
    };
    per_part(a.areas.size(), "areas"), per_part(a.samples.size(), "sample sets");
    per_part(a.frames.size(), "frames"), per_part(a.adjacency.size(), "adjacency lists");
    for (const double area : a.areas) w.f64(area);
    for (const PartSamples& s : a.samples) {
        if (s.triangles.size() != static_cast<std::size_t>(s.points.rows()))
            throw InvalidInput("cannot serialize samples with " + std::to_string(s.points.rows()) + " points and " +
                               std::to_string(s.triangles.size()) + " triangles");
        w.count(s.triangles.size());
        w.f64(s.spacing);
        for (Eigen::Index i = 0; i < s.points.rows(); ++i)
            for (int c = 0; c < 3; ++c) w.f64(s.points(i, c));
        for (const int t : s.triangles) w.i32(t);
    }
    for (const EigenTransform& t : a.frames) w.frame(t);
    w.count(a.contacts.size());
    for (const Contact& c : a.contacts) {
        w.i32(c.part_a), w.i32(c.part_b);
        w.ints(c.samples);
    }
    for (const auto& list : a.adjacency) w.ints(list);
    w.symmetry(a.symmetry);
    w.count(a.hierarchy.levels.size());
    for (const auto& level : a.hierarchy.levels) {
        w.count(level.size());
        for (const HierarchyNode& node : level) {
            w.ints(node.parts);
            w.i32(node.parent);
            w.ints(node.children);
            w.frame(node.frame);
            w.symmetry(node.symmetry);
            w.f64(node.area);
        }
    }
    for (const double ms : {a.ms_segmentation, a.ms_sampling, a.ms_contacts, a.ms_symmetry, a.ms_hierarchy, a.ms_total})
        w.f64(ms);
    w.u64(fnv1a(w.bytes.data(), w.bytes.size()));
    return std::move(w.bytes);
}

namespace {

/// Magic, version, checksum and mesh hash, in this order; the mesh hash stored.
std::uint64_t check_header(const std::string& bytes, std::uint64_t expected_hash) {
    if (bytes.size() < 4 || std::memcmp(bytes.data(), kMagic, 4) != 0)
        throw InvalidInput("the data is not a shapeblend analysis (" + std::to_string(bytes.size()) +
                           " bytes that do not start with \"SBAN\")" + kAgain);
    if (bytes.size() < kHeaderSize + kChecksumSize)
        throw InvalidInput("the cached analysis is truncated (" + std::to_string(bytes.size()) +
                           " bytes, shorter than its header)" + kAgain);
    Reader header(bytes.data() + 4, kHeaderSize - 4);
    const std::uint32_t version = header.u32();
    if (version != kVersion)
        throw InvalidInput("the cached analysis has format version " + std::to_string(version) +
                           "; this shapeblend reads version " + std::to_string(kVersion) + kAgain);
    const std::size_t body = bytes.size() - kChecksumSize;
    Reader trailer(bytes.data() + body, kChecksumSize);
    if (trailer.u64() != fnv1a(bytes.data(), body))
        throw InvalidInput("the cached analysis is damaged (its checksum does not match: truncated or modified)" +
                           std::string(kAgain));
    const std::uint64_t stored_hash = header.u64();
    if (stored_hash != expected_hash)
        throw InvalidInput("the cached analysis was made for another mesh (mesh hash " + std::to_string(stored_hash) +
                           ", this mesh has " + std::to_string(expected_hash) + "); analyse again");
    return stored_hash;
}

/// sizes and parts: faces, triangles and parts, each face's part (every part used), ascending labels,
/// the diagonal and the areas.
void read_parts(Reader& r, ShapeAnalysis& a) {
    const std::size_t F = r.count(4, "faces");
    const std::uint32_t T = r.u32();
    if (T > static_cast<std::uint32_t>(std::numeric_limits<std::int32_t>::max()) || T < F)
        Reader::fail("it lists " + std::to_string(T) + " triangles for " + std::to_string(F) + " faces");
    a.triangle_count = static_cast<int>(T);
    const std::size_t P = r.count(8 + 8 + 8 + 4 + 8 * 15 + 4, "parts");  // per part: label, area, samples, frame, adjacency
    if (P == 0 || P > F) Reader::fail("it lists " + std::to_string(P) + " parts for " + std::to_string(F) + " faces");
    a.face_parts.resize(F);
    std::vector<char> used(P, 0);
    for (int& p : a.face_parts) used[static_cast<std::size_t>(p = r.index(0, P, "face part"))] = 1;
    if (std::find(used.begin(), used.end(), 0) != used.end()) Reader::fail("a part has no faces");
    a.part_labels.resize(P);
    for (std::size_t p = 0; p < P; ++p) {
        a.part_labels[p] = r.i64();
        if (p > 0 && a.part_labels[p] <= a.part_labels[p - 1]) Reader::fail("the part labels are not ascending");
    }
    a.diagonal = r.finite("the diagonal");
    if (!(a.diagonal > 0.0)) Reader::fail("the diagonal is not positive");
    a.areas.resize(P);
    for (double& area : a.areas)
        if (!((area = r.finite("an area")) >= 0.0)) Reader::fail("an area is negative");
}

/// samples, frames, contacts, adjacency and the dominant symmetry of the P parts.
void read_part_data(Reader& r, ShapeAnalysis& a) {
    const std::size_t P = a.part_labels.size();
    a.samples.resize(P);
    for (PartSamples& s : a.samples) {
        const std::size_t S = r.count(3 * 8 + 4, "samples");
        if (S == 0) Reader::fail("a part has no samples");
        s.spacing = r.finite("a sample spacing");
        if (!(s.spacing >= 0.0)) Reader::fail("a sample spacing is negative");
        s.points.resize(static_cast<Eigen::Index>(S), 3);
        for (std::size_t i = 0; i < S; ++i)
            for (int c = 0; c < 3; ++c) s.points(static_cast<Eigen::Index>(i), c) = r.finite("a sample");
        s.triangles.resize(S);
        for (int& t : s.triangles) t = r.index(-1, static_cast<std::size_t>(a.triangle_count), "sample triangle");
    }
    a.frames.resize(P);
    for (EigenTransform& t : a.frames) t = r.frame();
    a.contacts.resize(r.count(12, "contacts"));
    for (Contact& c : a.contacts) {
        c.part_a = r.index(0, P, "contact part");
        c.part_b = r.index(0, P, "contact part");
        if (c.part_a == c.part_b) Reader::fail("a contact joins part " + std::to_string(c.part_a) + " to itself");
        c.samples = r.indices(static_cast<std::size_t>(a.samples[static_cast<std::size_t>(c.part_a)].points.rows()),
                              "contact samples");
    }
    a.adjacency.resize(P);
    for (std::size_t p = 0; p < P; ++p) {
        a.adjacency[p] = r.indices(P, "adjacent parts");
        if (std::find(a.adjacency[p].begin(), a.adjacency[p].end(), static_cast<int>(p)) != a.adjacency[p].end())
            Reader::fail("part " + std::to_string(p) + " is listed as adjacent to itself");
    }
    a.symmetry = r.symmetry(P, P);
}

/// hierarchy: its levels, each holding every part exactly once.
void read_hierarchy(Reader& r, std::size_t P, Hierarchy& hierarchy) {
    hierarchy.levels.resize(r.count(4, "hierarchy levels"));
    if (hierarchy.levels.empty()) Reader::fail("the hierarchy has no levels");
    std::vector<int> level_of_part(P);
    for (std::size_t k = 0; k < hierarchy.levels.size(); ++k) {
        auto& level = hierarchy.levels[k];
        level.resize(r.count(4 + 4 + 4 + 8 * 15 + 1 + 8 * 17 + 4 + 8, "hierarchy nodes"));
        if (level.empty() || (k == 0 && level.size() != 1))
            Reader::fail("hierarchy level " + std::to_string(k) + " has " + std::to_string(level.size()) + " nodes");
        std::fill(level_of_part.begin(), level_of_part.end(), 0);
        for (HierarchyNode& node : level) {
            node.parts = r.indices(P, "hierarchy node parts");
            for (std::size_t i = 0; i < node.parts.size(); ++i) {
                if (i > 0 && node.parts[i] <= node.parts[i - 1]) Reader::fail("a hierarchy node's parts are not ascending");
                ++level_of_part[static_cast<std::size_t>(node.parts[i])];
            }
            const std::size_t previous = k == 0 ? 0 : hierarchy.levels[k - 1].size();
            node.parent = r.index(k == 0 ? -1 : 0, previous, "hierarchy parent");
            node.children = r.indices(std::numeric_limits<std::int32_t>::max(), "hierarchy children");
            node.frame = r.frame();
            node.symmetry = r.symmetry(node.parts.size(), P);
            node.area = r.finite("a hierarchy node's area");
            if (!(node.area >= 0.0)) Reader::fail("a hierarchy node's area is negative");
        }
        if (std::any_of(level_of_part.begin(), level_of_part.end(), [](int n) { return n != 1; }))
            Reader::fail("hierarchy level " + std::to_string(k) + " does not hold every part exactly once");
    }
}

/// Parent and children links must agree (children are checked once the next level is known).
void check_hierarchy_links(const Hierarchy& hierarchy) {
    for (std::size_t k = 0; k < hierarchy.levels.size(); ++k)
        for (std::size_t i = 0; i < hierarchy.levels[k].size(); ++i) {
            const HierarchyNode& node = hierarchy.levels[k][i];
            const auto* next = k + 1 < hierarchy.levels.size() ? &hierarchy.levels[k + 1] : nullptr;
            for (const int c : node.children)
                if (!next || static_cast<std::size_t>(c) >= next->size() ||
                    (*next)[static_cast<std::size_t>(c)].parent != static_cast<int>(i))
                    Reader::fail("hierarchy node " + std::to_string(i) + " of level " + std::to_string(k) +
                                 " lists a child " + std::to_string(c) + " that is not its child");
            if (k > 0) {
                const auto& siblings = hierarchy.levels[k - 1][static_cast<std::size_t>(node.parent)].children;
                if (std::find(siblings.begin(), siblings.end(), static_cast<int>(i)) == siblings.end())
                    Reader::fail("hierarchy node " + std::to_string(i) + " of level " + std::to_string(k) +
                                 " is not among its parent's children");
            }
        }
}

}  // namespace

ShapeAnalysis from_bytes(const std::string& bytes, std::uint64_t expected_hash, AnalysisOptions* options_out) {
    ShapeAnalysis a;
    a.mesh_hash = check_header(bytes, expected_hash);
    Reader r(bytes.data() + kHeaderSize, bytes.size() - kChecksumSize - kHeaderSize);
    const AnalysisOptions options = read_options(r);
    read_parts(r, a);
    read_part_data(r, a);
    read_hierarchy(r, a.part_labels.size(), a.hierarchy);
    check_hierarchy_links(a.hierarchy);
    for (double* ms : {&a.ms_segmentation, &a.ms_sampling, &a.ms_contacts, &a.ms_symmetry, &a.ms_hierarchy, &a.ms_total})
        if (!((*ms = r.finite("a timing")) >= 0.0)) Reader::fail("a timing is negative");
    if (r.left() != 0) Reader::fail(std::to_string(r.left()) + " unexpected bytes follow the analysis");
    if (options_out) *options_out = options;
    return a;
}

}  // namespace shapeblend
