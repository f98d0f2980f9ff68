#include "bridgelb/io/vtk_image.hpp"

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
#include <fmt/format.h>

#include "bridgelb/core/error.hpp"

namespace bridgelb::io {

void write_vti(const std::string& path, const ImageData& img) {
    const std::size_t n = std::size_t(img.nx) * img.ny * img.nz;
    vtkNew<vtkImageData> grid;
    // VTK's image dimensions count points; cells are one fewer per axis.
    grid->SetDimensions(img.nx + 1, img.ny + 1, img.nz + 1);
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
    w->SetCompressorTypeToZLib();
    if (w->Write() != 1)
        throw RunError(fmt::format("VTK could not write '{}' (folder writable? disk full?)", tmp));
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw RunError(fmt::format("cannot rename '{}' to '{}': {}", tmp, path, ec.message()));
}

}  // namespace bridgelb::io
