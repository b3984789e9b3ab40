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

/// The face count an OFF header announces, or -1 when the file is not OFF.
std::int64_t off_face_count(const std::string& path) {
    std::ifstream in(path);
    std::string word;
    in >> word;
    if (word.find("OFF") == std::string::npos) return -1;
    std::int64_t vertices = 0, faces = -1;
    in >> vertices >> faces;
    return faces;
}

MeshFile read_with_openmesh(const std::string& path) {
    OpenMesh::PolyMesh_ArrayKernelT<> om;
    if (!OpenMesh::IO::read_mesh(om, path)) throw InvalidInput("cannot read '" + path + "' (unknown format or broken file)");
    const std::int64_t announced = lower_extension(path) == "off" ? off_face_count(path) : -1;
    if (announced >= 0 && announced != static_cast<std::int64_t>(om.n_faces()))
        throw InvalidInput("'" + path + "' announces " + std::to_string(announced) + " faces but only " +
                           std::to_string(om.n_faces()) + " could be read (non-manifold faces are dropped); "
                           "convert it to OBJ to read it whole");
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
    return lower_extension(path) == "obj" ? read_obj(path) : read_with_openmesh(path);
}

}  // namespace shapeblend
