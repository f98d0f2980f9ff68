#include "bridgelb/dem/output.hpp"

#include <fmt/format.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataSetAttributes.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkTypeInt64Array.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "bridgelb/core/error.hpp"

namespace bridgelb::dem {
namespace {

void add_vec(vtkPointData* pd, const char* name, const std::vector<Vec3>& v) {
    vtkNew<vtkDoubleArray> a;
    a->SetName(name);
    a->SetNumberOfComponents(3);
    a->SetNumberOfTuples(vtkIdType(v.size()));
    for (std::size_t i = 0; i < v.size(); ++i) a->SetTuple3(vtkIdType(i), v[i].x(), v[i].y(), v[i].z());
    pd->AddArray(a);
}

std::string xml_type(vtkDataArray* a) {
    switch (a->GetDataType()) {
        case VTK_DOUBLE:
            return "Float64";
        case VTK_FLOAT:
            return "Float32";
        case VTK_INT:
            return "Int32";
        case VTK_UNSIGNED_CHAR:
            return "UInt8";
        default:
            return a->GetDataTypeSize() == 8 ? "Int64" : "Int32";  // vtkTypeInt64Array
    }
}

PolyArrays arrays_of(vtkPolyData* pd) {
    PolyArrays out;
    auto list = [](vtkDataSetAttributes* d, std::vector<PolyArrays::Array>& to) {
        for (int k = 0; k < d->GetNumberOfArrays(); ++k)
            if (vtkDataArray* a = d->GetArray(k))
                to.push_back({a->GetName(), xml_type(a), a->GetNumberOfComponents()});
    };
    list(pd->GetPointData(), out.point);
    list(pd->GetCellData(), out.cell);
    return out;
}

void write(const std::string& path, vtkPolyData* pd, const std::map<std::string, std::string>& meta) {
    for (auto& [k, v] : meta) {
        vtkNew<vtkStringArray> s;
        s->SetName(k.c_str());
        s->InsertNextValue(v);
        pd->GetFieldData()->AddArray(s);
    }
    const std::string tmp = path + ".tmp.vtp";
    vtkNew<vtkXMLPolyDataWriter> w;
    w->SetFileName(tmp.c_str());
    w->SetInputData(pd);
    w->SetDataModeToBinary();
    w->SetCompressorTypeToLZ4();  // as the fluid's frames (io/vtk_image.cpp)
    if (w->Write() != 1) throw RunError(fmt::format("VTK could not write '{}'", tmp));
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw RunError(fmt::format("cannot rename '{}' to '{}': {}", tmp, path, ec.message()));
}

}  // namespace

PolyArrays write_particles_vtp(const std::string& path, const System& s,
                               const std::map<std::string, std::string>& meta,
                               const ExtraPointData& extra) {
    return write_particles_vtp(path, s.particles(), meta, extra);
}

PolyArrays write_particles_vtp(const std::string& path, const Particles& P,
                               const std::map<std::string, std::string>& meta,
                               const ExtraPointData& extra) {
    const vtkIdType n = vtkIdType(P.size());
    vtkNew<vtkPoints> pts;
    pts->SetDataTypeToDouble();
    pts->SetNumberOfPoints(n);
    vtkNew<vtkCellArray> verts;
    for (vtkIdType i = 0; i < n; ++i) {
        pts->SetPoint(i, P.x[i].x(), P.x[i].y(), P.x[i].z());
        verts->InsertNextCell(1, &i);
    }
    vtkNew<vtkPolyData> pd;
    pd->SetPoints(pts);
    pd->SetVerts(verts);
    auto* d = pd->GetPointData();
    vtkNew<vtkTypeInt64Array> id;
    id->SetName("id");
    vtkNew<vtkIntArray> sp, co;
    sp->SetName("species"), co->SetName("coordination");
    vtkNew<vtkDoubleArray> r;
    r->SetName("radius");
    vtkNew<vtkUnsignedCharArray> act;
    act->SetName("activated");
    for (vtkIdType i = 0; i < n; ++i) {
        id->InsertNextValue(P.id[i]), sp->InsertNextValue(P.species[i]), co->InsertNextValue(P.coordination[i]);
        r->InsertNextValue(P.r[i]), act->InsertNextValue(P.active[i]);
    }
    d->AddArray(id), d->AddArray(sp), d->AddArray(r), d->AddArray(co), d->AddArray(act);
    add_vec(d, "velocity", P.v);
    add_vec(d, "angular_velocity", P.w);
    add_vec(d, "force", P.f);
    // Grain temperatures, when a thermal field gives every grain one (never NaN on disk).
    const bool temperature =
        extra.temperature.value_or(n > 0 && std::all_of(P.temperature.begin(), P.temperature.end(),
                                                        [](double t) { return std::isfinite(t); }));
    if (temperature) {
        vtkNew<vtkDoubleArray> T;
        T->SetName("temperature [K]");
        for (double t : P.temperature) T->InsertNextValue(t);
        d->AddArray(T);
    }
    for (auto& [name, v] : extra.vectors)
        if (v.size() == P.size()) add_vec(d, name.c_str(), v);
    for (auto& [name, v] : extra.scalars) {
        if (v.size() != P.size()) continue;
        vtkNew<vtkDoubleArray> a;
        a->SetName(name.c_str());
        for (double x : v) a->InsertNextValue(x);
        d->AddArray(a);
    }
    write(path, pd, meta);
    return arrays_of(pd);
}

PolyArrays write_contacts_vtp(const std::string& path, const System& s,
                              const std::map<std::string, std::string>& meta,
                              const GrainLabels& labels) {
    return write_contacts_vtp(path, s.contacts(), s.particles().size(), meta, labels);
}

PolyArrays write_contacts_vtp(const std::string& path, const std::vector<ContactInfo>& cs,
                              std::size_t n, const std::map<std::string, std::string>& meta,
                              const GrainLabels& labels) {
    vtkNew<vtkPoints> pts;
    pts->SetDataTypeToDouble();
    vtkNew<vtkCellArray> lines;
    vtkNew<vtkDoubleArray> fn, ft;
    fn->SetName("normal_force");
    ft->SetName("tangential_force");
    ft->SetNumberOfComponents(3);
    vtkNew<vtkUnsignedCharArray> coh;
    coh->SetName("cohesive");
    vtkNew<vtkIntArray> wall;
    wall->SetName("wall");  // −1: particle pair, else the wall index
    std::vector<vtkNew<vtkTypeInt64Array>> lab(labels.size());
    for (std::size_t k = 0; k < labels.size(); ++k) {
        if (labels[k].second.size() != n)
            throw RunError(fmt::format("contact label '{}' has {} values for {} grains",
                                       labels[k].first, labels[k].second.size(), n));
        lab[k]->SetName(labels[k].first.c_str());
    }
    for (auto& c : cs) {
        vtkIdType ids[2] = {pts->InsertNextPoint(c.xi.data()), pts->InsertNextPoint(c.xj.data())};
        lines->InsertNextCell(2, ids);
        fn->InsertNextValue(c.fn);
        ft->InsertNextTuple3(c.ft.x(), c.ft.y(), c.ft.z());
        coh->InsertNextValue(c.cohesive ? 1 : 0);
        wall->InsertNextValue(c.j < 0 ? -1 - c.j : -1);
        for (std::size_t k = 0; k < labels.size(); ++k) {
            const auto& l = labels[k].second;
            const long long a = l[std::size_t(c.i)];
            lab[k]->InsertNextValue(c.j < 0 || l[std::size_t(c.j)] == a ? a : -1);
        }
    }
    vtkNew<vtkPolyData> pd;
    pd->SetPoints(pts);
    pd->SetLines(lines);
    auto* cd = pd->GetCellData();
    cd->AddArray(fn), cd->AddArray(ft), cd->AddArray(coh), cd->AddArray(wall);
    for (auto& a : lab) cd->AddArray(a);
    write(path, pd, meta);
    return arrays_of(pd);
}

EnergySeries::EnergySeries(const std::string& path, bool append)
    : f_(path, append ? std::ios::app : std::ios::trunc) {
    if (!f_) throw RunError("cannot write " + path);
    if (!append) f_ << "time_s,kinetic_J,gravity_J,elastic_J,particles,pair_contacts,wall_contacts,mean_coordination\n";
}

EnergyRow energy_row(const System& s) {
    return {s.time(),        s.kinetic_energy(), s.gravity_energy(), s.elastic_energy(),
            s.owned_count(), s.pair_contacts(),  s.wall_contacts(),  s.coordination_sum()};
}

void EnergySeries::add(const System& s) {
    add(energy_row(s));
}

void EnergySeries::add(const EnergyRow& r) {
    f_ << fmt::format("{:.9g},{:.9g},{:.9g},{:.9g},{},{},{},{:.6g}\n", r.time, r.kinetic, r.gravity,
                      r.elastic, r.particles, r.pair_contacts, r.wall_contacts,
                      r.mean_coordination());
    f_.flush();
}

}  // namespace bridgelb::dem
