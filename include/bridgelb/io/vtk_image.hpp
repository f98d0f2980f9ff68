#pragma once
// VTK XML image data (.vti) through the VTK library: compressed binary, SI units, one value
// per cell (cell data), with the case text, the git version and the units as field data; and
// the parallel index files that join one frame's pieces written on MPI ranks (.pvti for the
// fluid's images, .pvtp for the grains' poly data).
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "bridgelb/dem/output.hpp"

namespace bridgelb::io {

struct ImageField {
    std::string name;   ///< e.g. "velocity [m/s]"
    int components = 1;
    std::vector<double> values;  ///< nx·ny·nz·components, x fastest
};

struct ImageData {
    int nx = 0, ny = 0, nz = 0;  ///< cells
    /// Global index of the first cell: a piece of a decomposed lattice (origin stays the
    /// whole lattice's), written with VTK extent [lo, lo + n] so that the pieces fit together.
    int first[3] = {0, 0, 0};
    double origin[3] = {0, 0, 0};  ///< lower corner of the first cell, m
    double spacing = 1;            ///< m
    std::vector<ImageField> fields;
    std::vector<std::uint8_t> flags;  ///< optional cell flags (0 fluid, 1 solid, ...)
    std::map<std::string, std::string> metadata;  ///< stored as field data strings
};

/// Writes `path` atomically (temporary file, then rename). Throws RunError on failure and
/// refuses to write non-finite values (NaN would poison the file for ParaView users).
void write_vti(const std::string& path, const ImageData& img);

/// One piece of a parallel image: its file (relative to the .pvti) and first cell and size.
struct ImagePiece {
    std::string file;
    int first[3] = {0, 0, 0}, n[3] = {0, 0, 0};
};
/// The parallel image (.pvti, VTK's PImageData XML format) that joins pieces written by
/// write_vti into one image of nx·ny·nz cells: `like` gives origin, spacing and the cell
/// arrays' names and components (its values are not read). Atomic like write_vti.
void write_pvti(const std::string& path, const ImageData& like, int nx, int ny, int nz,
                const std::vector<ImagePiece>& pieces);
/// The parallel poly data (.pvtp, VTK's PPolyData XML format) that joins piece files (names
/// relative to it), each written with `arrays` (dem::write_particles_vtp and
/// write_contacts_vtp return them): ParaView opens it as one data set. Atomic like write_vti.
void write_pvtp(const std::string& path, const dem::PolyArrays& arrays,
                const std::vector<std::string>& pieces);

}  // namespace bridgelb::io
