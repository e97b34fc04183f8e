/// @file
/// Reader for Gmsh `.msh` meshes (ASCII format 4.1 and 2.2): the linear tetrahedra become a
/// validated `TetMesh`; errors name the file and line.
#pragma once

#include <charconv>
#include <cstddef>
#include <fstream>
#include <istream>
#include <limits>
#include <sstream>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "fulcrum/core/invalid_input.hpp"
#include "fulcrum/fem/mesh.hpp"

namespace fulcrum::fem {

/// A mesh read from Gmsh, with the file's tags.
struct GmshMesh {
  TetMesh mesh;                     ///< the linear tetrahedra (nodes used by no tetrahedron are dropped)
  std::vector<long> node_tags;      ///< Gmsh node tag of each mesh node
  std::vector<int> element_entity;  ///< Gmsh volume entity (format 4.1) or first tag, usually the physical group (2.2), per element
};

namespace detail {

// Line-oriented reader that knows the current line number for error messages.
class MshLines {
 public:
  MshLines(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {}

  bool next(std::string& line) {
    while (std::getline(in_, line)) {
      ++line_;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.find_first_not_of(" \t") != std::string::npos) return true;
    }
    return false;
  }
  std::string mustNext(const char* what) {
    std::string line;
    if (!next(line)) throw InvalidInput(name_ + ":" + std::to_string(line_), std::string("unexpected end of file, expected ") + what);
    return line;
  }
  [[noreturn]] void fail(const std::string& why) const { throw InvalidInput(name_ + ":" + std::to_string(line_), why); }
  template <class... T>
  void parse(const std::string& line, const char* what, T&... out) const {
    std::istringstream ss(line);
    ((ss >> out), ...);
    if (!ss) fail(std::string("malformed ") + what + ": '" + core::excerpt(line) + "'");
  }
  [[nodiscard]] int line() const noexcept { return line_; }

 private:
  std::istream& in_;
  std::string name_;
  int line_ = 0;
};

}  // namespace detail

/// Reads a Gmsh mesh from a stream: format 4.1 or 2.2, ASCII. Elements other than 4-node tetrahedra
/// (points, lines, triangles) are skipped; quadratic tetrahedra are refused. The result is validated
/// (`TetMesh::validate`).
/// @param in the stream
/// @param name used in error messages (the file name)
/// @throws InvalidInput "name:line: …" for a binary file, an unsupported version, a malformed line, an
///         element referencing an unknown node, no tetrahedra, or a mesh that fails validation
[[nodiscard]] inline GmshMesh readGmsh(std::istream& in, const std::string& name = "mesh.msh") {
  detail::MshLines lines(in, name);
  std::string line;
  double version = 0.0;
  std::string version_text;
  int file_type = 0, data_size = 0;
  std::vector<Eigen::Vector3d> nodes;
  std::vector<long> tags;
  std::unordered_map<long, int> index;
  std::vector<Tet> tets;
  std::vector<int> entity;
  std::vector<int> tet_lines;
  bool have_format = false, have_nodes = false, have_elements = false;
  const auto addNode = [&](long tag, const std::string& xyz) {
    Eigen::Vector3d x;
    lines.parse(xyz, "node coordinates", x.x(), x.y(), x.z());
    if (!index.emplace(tag, static_cast<int>(nodes.size())).second) lines.fail("node tag " + std::to_string(tag) + " defined twice");
    nodes.push_back(x);
    tags.push_back(tag);
  };
  const auto addTet = [&](const std::vector<long>& ids, int ent) {
    Tet t{};
    for (int a = 0; a < 4; ++a) {
      const auto it = index.find(ids[static_cast<std::size_t>(a)]);
      if (it == index.end()) lines.fail("element references unknown node tag " + std::to_string(ids[static_cast<std::size_t>(a)]));
      t[static_cast<std::size_t>(a)] = it->second;
    }
    tets.push_back(t);
    entity.push_back(ent);
    tet_lines.push_back(lines.line());
  };
  while (lines.next(line)) {
    if (line == "$MeshFormat") {
      lines.parse(lines.mustNext("version"), "$MeshFormat line", version_text, file_type, data_size);
      // The version as written ("4.1", "2.2"): a float comparison would print 4.1000000000000001 as
      // "4.100000".
      if (version_text == "4.1") {
        version = 4.1;
      } else if (version_text == "2.2") {
        version = 2.2;
      } else {
        lines.fail("unsupported .msh version '" + core::excerpt(version_text) + "' (4.1 and 2.2 are read)");
      }
      if (file_type != 0) lines.fail("binary .msh files are not supported: save the mesh as ASCII (Gmsh: -format msh41 -save_all)");
      have_format = true;
    } else if (line == "$Nodes") {
      if (!have_format) lines.fail("$Nodes before $MeshFormat");
      if (version == 2.2) {
        long n = 0;
        lines.parse(lines.mustNext("node count"), "node count", n);
        if (n < 0) lines.fail("negative node count");
        for (long k = 0; k < n; ++k) {
          const std::string l = lines.mustNext("node");
          std::istringstream ss(l);
          long tag = 0;
          std::string rest;
          if (!(ss >> tag)) lines.fail("malformed node line: '" + core::excerpt(l) + "'");
          std::getline(ss, rest);
          addNode(tag, rest);
        }
      } else {
        long blocks = 0, n = 0, lo = 0, hi = 0;
        lines.parse(lines.mustNext("$Nodes header"), "$Nodes header", blocks, n, lo, hi);
        if (blocks < 0 || n < 0) lines.fail("negative count in the $Nodes header");
        for (long b = 0; b < blocks; ++b) {
          int dim = 0, ent = 0, parametric = 0;
          long count = 0;
          lines.parse(lines.mustNext("node block"), "node block header", dim, ent, parametric, count);
          if (count < 0) lines.fail("negative node count in a node block");
          // Grown as the tags are read, never sized by the count: a count larger than the file
          // ends in "unexpected end of file", not in a huge allocation.
          std::vector<long> block_tags;
          for (long k = 0; k < count; ++k) {
            long tag = 0;
            lines.parse(lines.mustNext("node tag"), "node tag", tag);
            block_tags.push_back(tag);
          }
          for (const long tag : block_tags) addNode(tag, lines.mustNext("node coordinates"));
        }
      }
      if (lines.mustNext("$EndNodes") != "$EndNodes") lines.fail("expected $EndNodes");
      have_nodes = true;
    } else if (line == "$Elements") {
      if (!have_nodes) lines.fail("$Elements before $Nodes");
      if (version == 2.2) {
        long n = 0;
        lines.parse(lines.mustNext("element count"), "element count", n);
        if (n < 0) lines.fail("negative element count");
        for (long k = 0; k < n; ++k) {
          const std::string l = lines.mustNext("element");
          std::istringstream ss(l);
          long tag = 0;
          int type = 0, ntags = 0;
          if (!(ss >> tag >> type >> ntags) || ntags < 0) lines.fail("malformed element line: '" + core::excerpt(l) + "'");
          // Every tag takes at least two characters of the line.
          if (static_cast<std::size_t>(ntags) > l.size() / 2) lines.fail("element line with " + std::to_string(ntags) + " tags is too short for them");
          long first_tag = 0;
          for (int k = 0; k < ntags; ++k) {
            long v = 0;
            ss >> v;
            if (k == 0) first_tag = v;
          }
          if (!ss) lines.fail("malformed element tags: '" + core::excerpt(l) + "'");
          if (first_tag < std::numeric_limits<int>::min() || first_tag > std::numeric_limits<int>::max())
            lines.fail("physical tag " + std::to_string(first_tag) + " does not fit an int");
          if (type == 11) lines.fail("quadratic (10-node) tetrahedra are not supported: mesh with order 1");
          if (type != 4) continue;
          std::vector<long> ids(4);
          for (auto& v : ids) ss >> v;
          if (!ss) lines.fail("malformed tetrahedron line: '" + core::excerpt(l) + "'");
          addTet(ids, static_cast<int>(first_tag));
        }
      } else {
        long blocks = 0, n = 0, lo = 0, hi = 0;
        lines.parse(lines.mustNext("$Elements header"), "$Elements header", blocks, n, lo, hi);
        if (blocks < 0 || n < 0) lines.fail("negative count in the $Elements header");
        for (long b = 0; b < blocks; ++b) {
          int dim = 0, ent = 0, type = 0;
          long count = 0;
          lines.parse(lines.mustNext("element block"), "element block header", dim, ent, type, count);
          if (count < 0) lines.fail("negative element count in an element block");
          if (type == 11) lines.fail("quadratic (10-node) tetrahedra are not supported: mesh with order 1");
          for (long k = 0; k < count; ++k) {
            const std::string l = lines.mustNext("element");
            if (type != 4) continue;
            std::vector<long> ids(4);
            long tag = 0;
            lines.parse(l, "tetrahedron line", tag, ids[0], ids[1], ids[2], ids[3]);
            addTet(ids, ent);
          }
        }
      }
      if (lines.mustNext("$EndElements") != "$EndElements") lines.fail("expected $EndElements");
      have_elements = true;
    } else if (!line.empty() && line[0] == '$' && line.rfind("$End", 0) != 0) {
      // Another section ($Entities, $PhysicalNames, …): skip to its end.
      const std::string end = "$End" + line.substr(1);
      std::string l;
      while (lines.next(l) && l != end) {
      }
    }
  }
  if (!have_format) throw InvalidInput(name, "no $MeshFormat section: not a Gmsh mesh");
  if (!have_elements || tets.empty()) throw InvalidInput(name, "no 4-node tetrahedra");
  // Keep the nodes the tetrahedra use, in file order.
  std::vector<int> remap(nodes.size(), -1);
  GmshMesh out;
  for (Tet& t : tets) {
    for (int& i : t) {
      if (remap[static_cast<std::size_t>(i)] < 0) remap[static_cast<std::size_t>(i)] = 0;
    }
  }
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (remap[i] < 0) continue;
    remap[i] = static_cast<int>(out.mesh.nodes.size());
    out.mesh.nodes.push_back(nodes[i]);
    out.node_tags.push_back(tags[i]);
  }
  for (Tet& t : tets) {
    for (int& i : t) i = remap[static_cast<std::size_t>(i)];
  }
  out.mesh.elements = std::move(tets);
  out.element_entity = std::move(entity);
  try {
    out.mesh.validate();
  } catch (const InvalidInput& e) {
    // Name the file line of the offending element when the message names one.
    const std::string what = e.what();
    // The item is "element <index> (nodes …)"; other messages name nodes.
    if (e.item().rfind("element ", 0) == 0) {
      int el = -1;
      (void)std::from_chars(e.item().data() + 8, e.item().data() + e.item().size(), el);
      if (el >= 0 && el < static_cast<int>(tet_lines.size())) {
        throw InvalidInput(name + ":" + std::to_string(tet_lines[static_cast<std::size_t>(el)]), what);
      }
    }
    throw InvalidInput(name, what);
  }
  return out;
}

/// Reads a Gmsh mesh file (see the stream overload).
/// @throws InvalidInput when the file cannot be opened, or as the stream overload
[[nodiscard]] inline GmshMesh readGmsh(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InvalidInput(path, "cannot open");
  return readGmsh(in, path);
}

}  // namespace fulcrum::fem
