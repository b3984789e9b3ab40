#include "core/mesh_file.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

#include "core/errors.h"

namespace shapeblend {
namespace {

std::string lower_extension(const std::string& path) {
    const auto dot = path.find_last_of('.');
    std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

MeshFile read_obj(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw InvalidInput("cannot open '" + path + "'");
    MeshFile mesh;
    std::vector<double> xyz;
    std::int64_t group = -1;
    std::string line;
    mesh.offsets.push_back(0);
    for (std::size_t number = 1; std::getline(in, line); ++number) {
        std::istringstream words(line);
        std::string tag;
        words >> tag;
        if (tag == "v") {
            double x, y, z;
            if (!(words >> x >> y >> z)) throw InvalidInput(path + ":" + std::to_string(number) + ": bad vertex line");
            xyz.insert(xyz.end(), {x, y, z});
        } else if (tag == "o" || tag == "g") {
            std::string name;
            std::getline(words >> std::ws, name);
            mesh.part_names.push_back(name);
            group = static_cast<std::int64_t>(mesh.part_names.size()) - 1;
        } else if (tag == "f") {
            const auto vertex_count = static_cast<std::int64_t>(xyz.size() / 3);
            std::string corner;
            while (words >> corner) {
                std::int64_t i = 0;
                try {
                    i = std::stoll(corner.substr(0, corner.find('/')));
                } catch (const std::exception&) {
                    throw InvalidInput(path + ":" + std::to_string(number) + ": bad face corner '" + corner + "'");
                }
                const std::int64_t index = i < 0 ? vertex_count + i : i - 1;
                if (index < 0 || index >= vertex_count)
                    throw InvalidInput(path + ":" + std::to_string(number) + ": face index " + std::to_string(i) + " out of range");
                mesh.indices.push_back(index);
            }
            mesh.offsets.push_back(static_cast<std::int64_t>(mesh.indices.size()));
            if (group < 0) mesh.part_names.push_back("default"), group = 0;
            mesh.parts.push_back(group);
        }
    }
    mesh.vertices = Eigen::Map<const RowMatrixX3d>(xyz.data(), static_cast<Eigen::Index>(xyz.size() / 3), 3);
    return mesh;
}

/// The non-comment lines of a text file, split into words ('#' starts a comment).
std::vector<std::vector<std::string>> word_lines(std::ifstream& in) {
    std::vector<std::vector<std::string>> lines;
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream words(line.substr(0, line.find('#')));
        std::vector<std::string> list;
        for (std::string word; words >> word;) list.push_back(word);
        if (!list.empty()) lines.push_back(std::move(list));
    }
    return lines;
}

/// OFF (Object File Format): header word ending in "OFF", counts "V F E", V vertex lines (extra
/// columns such as colours ignored), F face lines "n i_1 … i_n". Polygon soup: non-manifold faces
/// are kept as they are.
MeshFile read_off(const std::string& path) {
    std::ifstream in(path);
    const auto lines = word_lines(in);
    const auto bad = [&](const std::string& what) { return InvalidInput("'" + path + "' is not a valid OFF file: " + what); };
    if (lines.empty() || lines[0][0].size() < 3 || lines[0][0].substr(lines[0][0].size() - 3) != "OFF")
        throw bad("it does not start with OFF");
    std::vector<std::string> counts(lines[0].begin() + 1, lines[0].end());
    std::size_t next = 1;
    if (counts.empty()) {
        if (lines.size() < 2) throw bad("no vertex and face counts");
        counts = lines[next++];
    }
    long long vertex_count = 0, face_count = 0;
    try {
        if (counts.size() < 2) throw bad("no vertex and face counts");
        vertex_count = std::stoll(counts[0]), face_count = std::stoll(counts[1]);
        const auto available = static_cast<long long>(lines.size() - next);
        if (vertex_count < 0 || face_count < 0 || vertex_count > available || face_count > available - vertex_count)
            throw bad("it announces " + counts[0] + " vertices and " + counts[1] + " faces but has fewer lines");
        MeshFile mesh;
        mesh.vertices.resize(vertex_count, 3);
        for (long long v = 0; v < vertex_count; ++v, ++next) {
            if (lines[next].size() < 3) throw bad("vertex " + std::to_string(v) + " has fewer than 3 coordinates");
            for (int k = 0; k < 3; ++k) mesh.vertices(v, k) = std::stod(lines[next][static_cast<std::size_t>(k)]);
        }
        mesh.offsets.push_back(0);
        for (long long f = 0; f < face_count; ++f, ++next) {
            const auto& words = lines[next];
            const long long n = std::stoll(words[0]);
            if (n < 0 || words.size() < static_cast<std::size_t>(n) + 1)
                throw bad("face " + std::to_string(f) + " lists fewer indices than it announces");
            for (long long i = 1; i <= n; ++i) mesh.indices.push_back(std::stoll(words[static_cast<std::size_t>(i)]));
            mesh.offsets.push_back(static_cast<std::int64_t>(mesh.indices.size()));
        }
        mesh.parts.assign(static_cast<std::size_t>(face_count), 0);
        mesh.part_names = {"mesh"};
        return mesh;
    } catch (const std::logic_error&) {  // std::stoll / std::stod on a word that is not a number
        throw bad("a count, coordinate or index is not a number");
    }
}

/// The vertex and face counts a PLY header announces ("element vertex N", "element face N").
std::pair<std::int64_t, std::int64_t> ply_counts(const std::string& path) {
    std::ifstream in(path);
    std::int64_t vertices = -1, faces = -1;
    for (std::string line; std::getline(in, line) && line.rfind("end_header", 0) != 0;) {
        std::istringstream words(line);
        std::string element, kind;
        std::int64_t count = -1;
        if (words >> element >> kind >> count && element == "element") {
            if (kind == "vertex") vertices = count;
            if (kind == "face") faces = count;
        }
    }
    return {vertices, faces};
}

MeshFile read_with_openmesh(const std::string& path) {
    OpenMesh::PolyMesh_ArrayKernelT<> om;
    if (!OpenMesh::IO::read_mesh(om, path)) throw InvalidInput("cannot read '" + path + "' (unknown format or broken file)");
    // OpenMesh's half-edge mesh drops or splits non-manifold faces; refuse rather than change the mesh.
    if (lower_extension(path) == "ply") {
        const auto [vertices, faces] = ply_counts(path);
        if (vertices != static_cast<std::int64_t>(om.n_vertices()) || faces != static_cast<std::int64_t>(om.n_faces()))
            throw InvalidInput("'" + path + "' announces " + std::to_string(vertices) + " vertices and " +
                               std::to_string(faces) + " faces but OpenMesh read " + std::to_string(om.n_vertices()) +
                               " and " + std::to_string(om.n_faces()) +
                               " (it splits or drops non-manifold faces); convert the file to OBJ or OFF");
    }
    MeshFile mesh;
    mesh.vertices.resize(static_cast<Eigen::Index>(om.n_vertices()), 3);
    for (const auto v : om.vertices()) {
        const auto p = om.point(v);
        mesh.vertices.row(v.idx()) << p[0], p[1], p[2];
    }
    mesh.offsets.push_back(0);
    for (const auto f : om.faces()) {
        for (const auto v : om.fv_ccw_range(f)) mesh.indices.push_back(v.idx());
        mesh.offsets.push_back(static_cast<std::int64_t>(mesh.indices.size()));
    }
    mesh.parts.assign(om.n_faces(), 0);
    mesh.part_names = {"mesh"};
    return mesh;
}

}  // namespace

MeshFile read_mesh_file(const std::string& path) {
    if (!std::ifstream(path)) throw InvalidInput("cannot open '" + path + "': no such file or not readable");
    const std::string extension = lower_extension(path);
    if (extension == "obj") return read_obj(path);
    if (extension == "off") return read_off(path);
    return read_with_openmesh(path);
}

}  // namespace shapeblend
