#include "bridgelb/io/vtk_image.hpp"

#include <fmt/format.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLImageDataWriter.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "bridgelb/core/error.hpp"

namespace bridgelb::io {
namespace {
// Through a temporary name and a rename, so a reader never sees half a file.
void write_text_atomically(const std::string& path, const std::string& text) {
    const std::string tmp = path + ".tmp";
    {
        std::ofstream o(tmp, std::ios::trunc);
        o << text;
        if (!o) throw RunError(fmt::format("cannot write '{}' (folder writable? disk full?)", tmp));
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw RunError(fmt::format("cannot rename '{}' to '{}': {}", tmp, path, ec.message()));
}
}  // namespace

void write_vti(const std::string& path, const ImageData& img) {
    const std::size_t n = std::size_t(img.nx) * img.ny * img.nz;
    vtkNew<vtkImageData> grid;
    // VTK's image dimensions count points; cells are one fewer per axis.
    grid->SetExtent(img.first[0], img.first[0] + img.nx, img.first[1], img.first[1] + img.ny,
                    img.first[2], img.first[2] + img.nz);
    grid->SetOrigin(img.origin[0], img.origin[1], img.origin[2]);
    grid->SetSpacing(img.spacing, img.spacing, img.spacing);
    for (auto& f : img.fields) {
        if (f.values.size() != n * f.components)
            throw std::logic_error(fmt::format("field '{}' has {} values, expected {}", f.name,
                                               f.values.size(), n * f.components));
        for (std::size_t i = 0; i < f.values.size(); ++i)
            if (!std::isfinite(f.values[i]))
                throw RunError(fmt::format("refusing to write '{}': field '{}' is not finite at cell {}",
                                           path, f.name, i / f.components));
        vtkNew<vtkDoubleArray> a;
        a->SetName(f.name.c_str());
        a->SetNumberOfComponents(f.components);
        a->SetNumberOfTuples(vtkIdType(n));
        std::copy(f.values.begin(), f.values.end(), a->GetPointer(0));
        grid->GetCellData()->AddArray(a);
    }
    if (!img.flags.empty()) {
        vtkNew<vtkUnsignedCharArray> a;
        a->SetName("cell_flag");
        a->SetNumberOfTuples(vtkIdType(n));
        std::copy(img.flags.begin(), img.flags.end(), a->GetPointer(0));
        grid->GetCellData()->AddArray(a);
    }
    for (auto& [k, v] : img.metadata) {
        vtkNew<vtkStringArray> s;
        s->SetName(k.c_str());
        s->InsertNextValue(v);
        grid->GetFieldData()->AddArray(s);
    }
    const std::string tmp = path + ".tmp.vti";
    vtkNew<vtkXMLImageDataWriter> w;
    w->SetFileName(tmp.c_str());
    w->SetInputData(grid);
    w->SetDataModeToBinary();
    // LZ4: a quickstart frame (270 000 cells, 7 arrays) writes in 0.05 s against zlib's 0.27 s,
    // 8 % larger (docs/performance.md, "Frames with LZ4"). ParaView and VTK read either.
    w->SetCompressorTypeToLZ4();
    if (w->Write() != 1)
        throw RunError(fmt::format("VTK could not write '{}' (folder writable? disk full?)", tmp));
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw RunError(fmt::format("cannot rename '{}' to '{}': {}", tmp, path, ec.message()));
}

void write_pvti(const std::string& path, const ImageData& like, int nx, int ny, int nz,
                const std::vector<ImagePiece>& pieces) {
    // PImageData (VTK file formats, "Parallel File Formats"): the whole extent in points, the
    // cell arrays' declarations, and one Piece per file with its extent.
    std::string x =
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PImageData\" version=\"1.0\" "
        "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n";
    x += fmt::format(
        "  <PImageData WholeExtent=\"0 {} 0 {} 0 {}\" GhostLevel=\"0\" Origin=\"{:.17g} {:.17g} "
        "{:.17g}\" "
        "Spacing=\"{:.17g} {:.17g} {:.17g}\">\n    <PCellData>\n",
        nx, ny, nz, like.origin[0], like.origin[1], like.origin[2], like.spacing, like.spacing,
        like.spacing);
    for (auto& f : like.fields)
        x += fmt::format(
            "      <PDataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{}\"/>\n", f.name,
            f.components);
    if (!like.flags.empty()) x += "      <PDataArray type=\"UInt8\" Name=\"cell_flag\"/>\n";
    x += "    </PCellData>\n";
    for (auto& p : pieces)
        x += fmt::format("    <Piece Extent=\"{} {} {} {} {} {}\" Source=\"{}\"/>\n", p.first[0],
                         p.first[0] + p.n[0], p.first[1], p.first[1] + p.n[1], p.first[2],
                         p.first[2] + p.n[2], p.file);
    x += "  </PImageData>\n</VTKFile>\n";
    write_text_atomically(path, x);
}

void write_pvtp(const std::string& path, const dem::PolyArrays& arrays,
                const std::vector<std::string>& pieces) {
    // PPolyData: the point and cell arrays' declarations, the points' type, one Piece per file.
    std::string x =
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"PPolyData\" version=\"1.0\" "
        "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <PPolyData GhostLevel=\"0\">\n";
    auto declare = [&](const char* tag, const std::vector<dem::PolyArrays::Array>& list) {
        x += fmt::format("    <{}>\n", tag);
        for (const auto& a : list)
            x += fmt::format(
                "      <PDataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\"/>\n", a.type,
                a.name, a.components);
        x += fmt::format("    </{}>\n", tag);
    };
    declare("PPointData", arrays.point);
    declare("PCellData", arrays.cell);
    x += "    <PPoints>\n      <PDataArray type=\"Float64\" NumberOfComponents=\"3\"/>\n"
         "    </PPoints>\n";
    for (const auto& p : pieces) x += fmt::format("    <Piece Source=\"{}\"/>\n", p);
    x += "  </PPolyData>\n</VTKFile>\n";
    write_text_atomically(path, x);
}

}  // namespace bridgelb::io
